// The outlier policy each update strategy asks about every row (Bitcraze keeps it in its own file
// too): the gate with hysteresis (gating.hpp) and the robust weight of the one loss family
// (models/robust_loss.hpp), from the row's normalised innovation e = ν / sqrt(S).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "rtls/models/robust_loss.hpp"
#include "rtls/track/gating.hpp"

namespace rtls::track {

/// A row's e² counts at most this much in UpdateStats::nis_capped (5 σ: a gated outlier's share is bounded).
inline constexpr double kNisCap = 25.0;

/// What the strategies report about one epoch's update.
struct UpdateStats {
  int rows = 0, accepted = 0, gated = 0, outliers = 0, downweighted = 0, iterations = 0;
  double nis = 0.0, residual_sq = 0.0;
  double nis_capped = 0.0;  ///< Σ min(e², kNisCap) over the rows judged
  uint64_t used = 0;        ///< bit i: measurement i of the epoch contributed
};

class RowJudge {
 public:
  RowJudge(GateState& gate, const GateOptions& options, Loss loss, double k, double nis_clamp)
      : gate_(gate), options_(options), loss_(loss), k_(k), nis_clamp_(nis_clamp) {}

  /// Whether the row with normalised innovation e is used, and its weight (R_eff = R / weight).
  /// dt_row is the share of the epoch's time step the gate's hysteresis counts for this row.
  bool operator()(double e, double dt_row, double& weight, UpdateStats& st) const {
    ++st.rows;
    st.nis += std::min(e * e, nis_clamp_);
    st.nis_capped += std::min(e * e, kNisCap);
    if (std::abs(e) > options_.threshold) ++st.outliers;
    if (!gate_row(gate_, options_, e, dt_row)) {
      ++st.gated;
      return false;
    }
    // While the gate is open (re-acquiring), a redescending loss could reject the very rows that pull
    // the filter back: Huber then.
    const bool redescending = loss_ == Loss::kTukey || loss_ == Loss::kCauchy;
    weight = loss_weight(gate_.open && redescending ? Loss::kHuber : loss_, e, k_);
    if (!(weight > 0.0)) {
      ++st.gated;
      return false;
    }
    if (weight < 1.0) ++st.downweighted;
    return true;
  }

 private:
  GateState& gate_;
  const GateOptions& options_;
  Loss loss_;
  double k_;
  double nis_clamp_;
};

}  // namespace rtls::track
