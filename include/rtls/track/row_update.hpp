// One scalar row against a state: its Jacobian over the whole state (position block and anchor-bias
// columns), its innovation and variance. Every EKF strategy linearises rows with this one function
// (the sequential update at the current state, the batch and iterated updates at the prior and at
// each iterate), so the model → H → bias → innovation chain exists once.
#pragma once

#include "rtls/core/anchor.hpp"
#include "rtls/track/observation.hpp"
#include "rtls/track/state.hpp"

namespace rtls::track {

struct RowLinearisation {
  bool valid = false;  ///< false where the row's model is undefined at x (it is then not used)
  StateRow h;          ///< ∂(h + bias)/∂x, size of the state
  double nu = 0.0;     ///< z − h(x) − bias(x), wrapped for angles
  double r = 0.0;      ///< σ² of the row
};

/// Position of a state vector x (or a column of sigma points) laid out as s (z = s.fixed_z in 2D).
template <class V>
Vec3 position_of(const TrackState& s, const V& x) {
  return s.dims == 3 ? Vec3(x(0), x(1), x(2)) : Vec3(x(0), x(1), s.fixed_z);
}

/// Row o linearised at x, a state vector in the layout of s (dims, fixed_z, bias states).
RowLinearisation linearise_row(const ScalarObs& o, const AnchorSet& anchors, const TrackState& s,
                               const StateVec& x);

}  // namespace rtls::track
