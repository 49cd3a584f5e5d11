// Measurement schemes: what one ranging round (TWR), one blink (TDOA) or one angle set (AoA) of a tag
// at a known position produces, with every noise model of noise.hpp, the clocks of clock.hpp and the
// link of propagation.hpp. Equations in docs/simulation.md §Schemes; TWR clock terms after
// ranging-twr.md §6.1 (A = the tag, the initiator; B = the anchor, the responder; e = clock drift):
//   SS-TWR:  ΔT = T·e_A + ½(e_A − e_B)·t_pB
//   DS-TWR:  ΔT = ½T(e_A + e_B) + ¼(e_A − e_B)(t_pB − t_pA)
//   ADS-TWR: ΔT = ½T(e_A + e_B)
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "rtls/core/inter_anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/core/rx_diagnostics.hpp"
#include "rtls/sim/propagation.hpp"

namespace rtls::sim {

/// Everything a scheme needs besides the tag: the scenario, its propagation model, one clock per
/// anchor (index = anchor index) and per tag, the shared generator and the outputs' loss counters.
struct SchemeContext {
  const Scenario& scenario;
  const Propagation& propagation;
  std::vector<Clock>& anchor_clocks;
  std::vector<Clock>& tag_clocks;
  std::mt19937_64& rng;
  std::vector<RxDiagnostics>* diagnostics = nullptr;  ///< appended to when not null
  int lost_packets = 0;                               ///< random packet loss
  int lost_weak = 0;                                  ///< below the receiver sensitivity
};

/// Range error (m) of the clock terms of a TWR method over distance d: the ranging layer's closed form
/// (ranging/twr_error.hpp) with the tag as initiator A and no TEEM delay error.
double twr_clock_error(ranging::TwrMethod method, double distance, double e_tag, double e_anchor,
                       double reply_b, double reply_a);

/// One TWR round of tag k at position p (time t): one range per anchor that answered.
std::vector<RangeMeas> twr_round(SchemeContext& ctx, int k, const Vec3& p, double t,
                                 std::span<const Body> bodies);

/// One blink of tag k: TDOAs against the first anchor that received it (the scenario's first anchor
/// when it did).
std::vector<TdoaMeas> tdoa_blink_at(SchemeContext& ctx, int k, const Vec3& p, double t,
                                    std::span<const Body> bodies);

/// One AoA set of tag k: azimuth and elevation at every AoA sensor that received it.
std::vector<AoaMeas> aoa_set(SchemeContext& ctx, int k, const Vec3& p, double t,
                             std::span<const Body> bodies);

/// Ranges between every pair of anchors (ADS-TWR, the range noise model), `rounds` times at the
/// scheme's rate.
/// `diagnostics` (if given) gets one receive-diagnostics record per range, drawn from `diag_rng`
/// so that the ranges themselves do not depend on whether they are written.
std::vector<InterAnchorRange> inter_anchor_ranges(SchemeContext& ctx, int rounds,
                                                  std::vector<RxDiagnostics>* diagnostics = nullptr,
                                                  std::mt19937_64* diag_rng = nullptr);

}  // namespace rtls::sim
