// Noise models of simulated UWB measurements (equations in docs/simulation.md §Noise):
//   Gaussian + distance-dependent:  σ(d) = sigma + sigma_per_m · d
//   close-range bias (PATD, ranging-twr.md §12.3): below d_c, bias b_c·(1 − d/d_c) and extra 1σ s_c·(1 −
//   d/d_c) multipath spikes: with probability p a positive Exponential(mean scale) excess NLOS bias from
//   geometry: the material excess of every obstacle on the direct path (materials.hpp) quantisation: round(x
//   / q)·q (time stamps, integer-mm logs, TDC steps)
// Every function takes its generator explicitly; the persistent per-link draws come from a hash of
// (seed, keys) so that they do not depend on the order in which links are visited.
#pragma once

#include <cstdint>
#include <random>
#include <span>

#include "rtls/sim/materials.hpp"
#include "rtls/sim/obstacles.hpp"

namespace rtls::sim {

struct RangeNoise {
  double sigma = 0.02;       ///< m, 1σ at zero distance
  double sigma_per_m = 0.0;  ///< m of 1σ per m of distance
  double multipath_probability = 0.0;
  double multipath_scale = 0.10;  ///< m, mean of a spike
  double close_range = 0.75;      ///< m, d_c; 0 disables the close-range model
  double close_bias = 0.10;       ///< m, b_c at d → 0
  double close_sigma = 0.05;      ///< m, s_c at d → 0
  double quantisation = 0.0;      ///< m, step of the reported value (0 = none)
};

/// σ(d) of the Gaussian part.
double range_sigma(const RangeNoise& n, double distance);
/// Mean bias below the close-range limit (0 beyond it).
double close_range_bias(const RangeNoise& n, double distance);
/// Extra 1σ below the close-range limit (0 beyond it).
double close_range_sigma(const RangeNoise& n, double distance);
/// A multipath spike (≥ 0; 0 with probability 1 − p).
double multipath_spike(const RangeNoise& n, std::mt19937_64& rng);
/// round(x / step)·step; x itself for step ≤ 0.
double quantise(double x, double step);

/// A standard normal variate that depends only on (seed, a, b, c): splitmix64 hashing + Box–Muller.
double hashed_normal(uint64_t seed, uint64_t a, uint64_t b, uint64_t c);

/// NLOS excess path length (m, ≥ 0) of one measurement over the given crossings. link_seed
/// identifies the link (tag, anchor) so that X_link is persistent; rng gives the per-measurement part.
double nlos_excess(std::span<const Crossing> crossings, std::span<const Material> materials, uint64_t seed,
                   uint64_t link, std::mt19937_64& rng);
/// Direct-path attenuation (dB) over the crossings.
double nlos_attenuation(std::span<const Crossing> crossings, std::span<const Material> materials);

}  // namespace rtls::sim
