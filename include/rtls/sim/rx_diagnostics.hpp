// A DW1000-like diagnostics record for one simulated reception (docs/simulation.md §Diagnostics):
//   rx  = P0 − 20·log10(d) − κ·A                    (total received power; multipath keeps most of it)
//   fp  = P0 − 20·log10(d) − A − Δ₀,  Δ₀ ~ N(4.12, 1.13²) dB, ≥ 0   (first path)
// with P0 = −72.7 dBm at 1 m, A the obstacles' direct-path attenuation and κ = 0.3, so that rx − fp is
// ≈ 4 dB in LOS and ≈ 11 dB behind a person (nlos-identification.md: 4.12 ± 1.13 and 10.75 ± 5.51 dB).
// The raw registers (F1..F3, C, N) are then chosen so that eqs. 5.1/5.2 with A = 121.74 give fp, rx.
#pragma once

#include <random>
#include <string>

#include "rtls/core/rx_diagnostics.hpp"
#include "rtls/sim/propagation.hpp"

namespace rtls::sim {

inline constexpr double kPowerAt1m = -72.7;  ///< dBm, fitted to the public DW1000 record at 5.36 m

RxDiagnostics rx_diagnostics(double t, const std::string& tag, const std::string& anchor, const Link& link,
                             std::mt19937_64& rng);

/// Received power alone (dBm), for the sensitivity check.
double rx_power_dbm(const Link& link);

}  // namespace rtls::sim
