#include "rtls/quality/paper_eq34.hpp"

#include "rtls/models/range_model.hpp"

namespace rtls::quality {

Mat3 tdoa_fim_paper_eq34(const AnchorSet& anchors, int ref_index, const Vec3& p, double sigma_per_arrival) {
  if (ref_index < 0 || ref_index >= anchors.size() || !(sigma_per_arrival > 0.0)) return nan_mat3();
  const models::ScalarPrediction ref = models::predict_range(p, anchors.position(ref_index));
  if (!ref.valid) return nan_mat3();
  Mat3 jtj = Mat3::Zero();
  for (int i = 0; i < anchors.size(); ++i) {
    if (i == ref_index) continue;
    const models::ScalarPrediction r = models::predict_range(p, anchors.position(i));
    if (!r.valid) return nan_mat3();
    const Row3 row = r.jacobian - ref.jacobian;  // (u_i − u_ref)ᵀ
    jtj += row.transpose() * row;
  }
  // σ_Δυ² = σ_1² + σ_j² = 2σ² for every difference, treated as independent (the paper's (27)–(28)).
  return jtj / (2.0 * sigma_per_arrival * sigma_per_arrival);
}

}  // namespace rtls::quality
