// The input of scoring: time-stamped positions of tags, either truth samples or estimates. Plain
// data so that eval needs nothing but core; io/track_io.hpp reads and writes these files.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "rtls/core/fix.hpp"
#include "rtls/core/types.hpp"

namespace rtls::eval {

struct TrackPoint {
  double t = 0.0;                   ///< s
  std::string tag;                  ///< empty = untagged (truth of a single-tag log)
  Vec3 p = nan_vec3();              ///< m; a non-finite z marks a 2-D-only point
  Mat3 cov = Mat3::Constant(kNaN);  ///< m², the estimate's own covariance where it states one
  uint32_t flags = 0;               ///< fix_flag bits of an estimate
};

/// The positions of fixes, as estimates to be scored.
std::vector<TrackPoint> track_from_fixes(std::span<const Fix> fixes);

}  // namespace rtls::eval
