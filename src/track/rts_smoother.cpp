#include "rtls/track/rts_smoother.hpp"

#include <Eigen/Cholesky>

namespace rtls::track {

void rts_smooth(std::span<const SmootherStep> steps, const MotionModel& m, const TrackState& shape,
                std::vector<SmoothedState>& out) {
  const size_t n = steps.size();
  out.assign(n, {});
  for (size_t k = 0; k < n; ++k) out[k] = {steps[k].x_upd, steps[k].p_upd};
  if (n < 2) return;
  TrackState layout = shape;
  StateMat f, q;
  for (size_t k = n - 1; k-- > 0;) {
    const SmootherStep& next = steps[k + 1];
    if (next.restart || next.x_pred.size() != steps[k].x_upd.size()) continue;  // segment boundary
    layout.x = steps[k].x_upd;  // state_transition reads the size and the bias block from the layout
    state_transition(m, layout, next.dt, f, q);
    // C = P_k|k Fᵀ P_{k+1|k}⁻¹ = (P_{k+1|k}⁻¹ F P_k|k)ᵀ, P symmetric.
    const Eigen::LDLT<StateMat> ldlt(next.p_pred);
    if (ldlt.info() != Eigen::Success) continue;
    const StateMat fp = f * steps[k].p_upd;
    const StateMat ct = ldlt.solve(fp);
    const StateMat c = ct.transpose();
    out[k].x = steps[k].x_upd + c * (out[k + 1].x - next.x_pred);
    StateMat dp = out[k + 1].P - next.p_pred;
    StateMat p = steps[k].p_upd + c * dp * ct;
    out[k].P = 0.5 * (p + p.transpose());
  }
}

}  // namespace rtls::track
