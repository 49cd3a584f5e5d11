#include "rtls/track/row_update.hpp"

#include "rtls/track/anchor_bias.hpp"

namespace rtls::track {

RowLinearisation linearise_row(const ScalarObs& o, const AnchorSet& anchors, const TrackState& s,
                               const StateVec& x) {
  RowLinearisation out;
  const auto pr = predict_obs(o, anchors, position_of(s, x));
  if (!pr.valid) return out;
  out.h = StateRow::Zero(s.size());
  out.h.head(s.dims) = pr.jacobian.head(s.dims);
  add_bias_jacobian(o, s, out.h);
  out.nu = innovation(o, pr.value + bias_of(o, s, x));
  out.r = o.sigma * o.sigma;
  out.valid = true;
  return out;
}

}  // namespace rtls::track
