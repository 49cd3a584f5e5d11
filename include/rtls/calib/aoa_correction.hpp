// AoA offset correction (aoa-uncertainty.md §3). The correction vector of Jachimczyk, Dziak and
// Kulesza (2017, eq. 11–12) is the mean offset of the fixes of one sensor pair at reference points of
// known position,
//   kv = (1 / (K·M·N)) Σ_m Σ_n Σ_k (p̂_{k,n,m} − p_m)          (estimate − true, as in their eq. 1)
// and is subtracted from every later fix. The region-based correction is that paper's stated future
// work: the offsets grow with the distance from the sensors (an angle bias δ moves a fix by ≈ ρ·δ), so
// the reference samples are split into regions by ρ = mean distance of the fix from the active sensors,
// each region gets its own kv, and a fix is corrected with the kv interpolated linearly in ρ between the
// region centres (held constant beyond the first and last).
#pragma once

#include <span>
#include <vector>

#include "rtls/core/types.hpp"

namespace rtls::calib {

struct ReferenceSample {
  Vec3 estimate;  ///< a fix (or the mean of N fixes) at the reference point
  Vec3 truth;     ///< the surveyed position of the reference point
};

/// kv of eq. 11–12 over all samples (every sample weighs the same); zero for no samples.
Vec3 correction_vector(std::span<const ReferenceSample> samples);

/// ρ: mean distance from the sensors (the adaptive factor).
double sensor_distance(const Vec3& p, std::span<const Vec3> sensors);

struct RegionCorrection {
  std::vector<Vec3> sensors;
  std::vector<double> centre;  ///< mean ρ of each region's samples, ascending
  std::vector<Vec3> kv;        ///< offset of each region
  Vec3 global = Vec3::Zero();  ///< eq. 11–12 over all samples

  /// The offset expected at a fix p (interpolated in ρ(p)); global when there are no regions.
  Vec3 offset_at(const Vec3& p) const;
  Vec3 correct(const Vec3& p) const { return p - offset_at(p); }
};

/// Splits the samples into `regions` groups of equal count by ρ of their estimates (a fix's ρ is known
/// at run time, its true position is not). Regions with fewer than min_samples are merged into their
/// neighbour.
RegionCorrection fit_region_correction(std::span<const ReferenceSample> samples,
                                       std::span<const Vec3> sensors, int regions, int min_samples = 3);

}  // namespace rtls::calib
