#include "rtls/eval/track.hpp"

namespace rtls::eval {

std::vector<TrackPoint> track_from_fixes(std::span<const Fix> fixes) {
  std::vector<TrackPoint> out;
  out.reserve(fixes.size());
  for (const auto& f : fixes) out.push_back({f.t, f.tag, f.p, f.cov, f.flags});
  return out;
}

}  // namespace rtls::eval
