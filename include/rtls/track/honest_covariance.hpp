// The covariance a fix reports, made to cover real errors that the filter's white-noise model
// cannot see. Two effects, both learned from the filter's own residuals (no truth, no per-site tuning):
//
// 1. Errors that persist from epoch to epoch (antenna delays, multipath that changes slowly,
//    anchor survey errors): the filter averages them as if independent, so P shrinks below the error.
//    Per kind, the lag-1 correlation ρ of each row's normalised residual with the same row's residual of
//    the previous epoch is learned (an exponentially forgetting estimate over rows that repeat within
//    max_dt). With row errors e = w + b (white w, persistent b), ρ ≈ var(b) / var(e), and b maps into the
//    position as a one-shot fix would map it: C_b = (Σ hᵀ h / (ρ r))⁻¹ over the epoch's rows.
// 2. Epochs the filter does not explain: the recent mean of the rows' e² (e = ν / √S, each capped at
//    kNisCap = 25 so that one gated outlier adds a bounded amount) above 1 scales the covariance by it;
//    above flag_nis the fix is flagged high_residual.
//
// Reported covariance = max(1, mean e²) · (P + C_b). On white Gaussian noise ρ → 0 and mean e² → 1,
// so the fix reports P (tests/track/honest_covariance_test.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "rtls/track/adaptive_noise.hpp"
#include "rtls/track/observation.hpp"
#include "rtls/track/row_update.hpp"
#include "rtls/track/state.hpp"

namespace rtls::track {

struct HonestCovarianceOptions {
  bool enabled = true;
  double window = 400.0;     ///< rows: memory of the learned correlation
  double prior_rows = 40.0;  ///< weight of the prior ρ = 0
  double max_dt = 0.5;       ///< s: a row's previous residual older than this does not pair
  double max_rho = 0.95;
  double nis_window = 10.0;  ///< epochs: memory of the mean e²
  double z_clamp = 4.0;      ///< normalised residuals beyond ±z_clamp count as ±z_clamp in ρ
  double flag_nis = 4.0;     ///< mean e² above this flags the fix high_residual
  /// Persistent errors belong to anchors (rows sharing an anchor share its error); off: to rows.
  bool per_anchor = true;
};

class HonestCovariance {
 public:
  HonestCovariance() { reset(); }
  void reset();
  double rho(int kind) const { return rho_[static_cast<size_t>(kind)]; }
  double mean_nis() const { return nis_; }
  /// One epoch after its update: the rows as used (σ with the learned scale), each linearised at the
  /// posterior (`at`), the posterior, the
  /// epoch's time, and the update's judged rows and their Σ min(e², kNisCap) (UpdateStats).
  void learn(const HonestCovarianceOptions& o, const ObsList& rows, std::span<const RowLinearisation> at,
             const TrackState& posterior, double t, int judged_rows, double clamped_nis);
  /// The covariance the fix reports, and whether it is flagged high_residual.
  Mat3 report(const HonestCovarianceOptions& o, const TrackState& posterior, bool& high_residual) const;

 private:
  struct Last {
    uint32_t key = 0;  // 0 = empty
    double t = 0.0, z = 0.0;
  };
  static constexpr size_t kSlots = 256;
  Last* slot(uint32_t key);
  // Rows sharing one persistent error in an epoch: Σ h w c over them (u), Σ of their share of the
  // persistent variance (s2) and how many (n).
  struct Group {
    uint64_t id = 0;
    Vec3 u = Vec3::Zero();
    double s2 = 0.0;
    int n = 0;
  };
  static constexpr uint64_t kAnchorGroup = uint64_t{1} << 40;
  Group& group(uint64_t id);
  std::array<Group, kMaxRows * models::kMaxAnchorsPerMeasurement> groups_{};
  int groups_n_ = 0;

  std::array<Last, kSlots> last_{};
  std::array<double, kKinds> sxy_{}, sxx_{}, syy_{}, n_{}, rho_{};
  double nis_ = 1.0;
  Mat3 floor_ = Mat3::Zero();  // C_b of the last epoch learned
};

}  // namespace rtls::track
