// Infrastructure TDOA blinks from a static tag: each anchor timestamps the blink with Gaussian timing
// jitter, a TDC quantises each difference against the reference anchor. Deterministic for a seed.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"

namespace rtls::sim {

struct TdoaBlinkOptions {
  int reference = 0;               ///< anchor index all differences are taken against
  double arrival_jitter = 50e-12;  ///< s, 1σ per anchor arrival time
  double tdc_resolution = 25e-12;  ///< s, quantisation step of the difference (0 = none)
  double speed_of_light = 299'792'458.0;
};

/// TDOAs from per-anchor arrival times (s; NaN = not received) against arrivals[reference]; each
/// difference is quantised to tdc_resolution and gets sigma = c·sqrt(2·arrival_jitter² + q²/12).
/// Nothing if the reference did not receive.
std::vector<TdoaMeas> tdoas_from_arrivals(std::span<const double> arrivals, int reference,
                                          const TdoaBlinkOptions& options);

/// One blink: TDOAs against the reference anchor with their 1σ (jitter and quantisation combined).
Epoch tdoa_blink(const AnchorSet& anchors, const Vec3& tag_position, double t,
                 const TdoaBlinkOptions& options, std::mt19937_64& rng);

}  // namespace rtls::sim
