#include "rtls/eval/match.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace rtls::eval {

Interpolated interpolate(std::span<const TrackPoint> sorted, double t, double max_gap) {
  Interpolated out;
  if (sorted.empty() || !(t >= sorted.front().t) || !(t <= sorted.back().t)) return out;
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), t,
                                   [](const TrackPoint& p, double value) { return p.t < value; });
  if (it->t == t) return {InterpStatus::kOk, it->p};
  const TrackPoint& b = *it;
  const TrackPoint& a = *(it - 1);  // exists: t > front().t here
  if (b.t - a.t > max_gap) {
    out.status = InterpStatus::kGap;
    return out;
  }
  const double w = (t - a.t) / (b.t - a.t);
  return {InterpStatus::kOk, a.p + w * (b.p - a.p)};
}

MatchResult match_to_truth(std::span<const TrackPoint> estimates, std::span<const TrackPoint> truth,
                           const MatchOptions& options) {
  const bool tagged =
      std::any_of(truth.begin(), truth.end(), [](const TrackPoint& p) { return !p.tag.empty(); });
  std::map<std::string, std::vector<TrackPoint>> tracks;
  for (const auto& p : truth) tracks[tagged ? p.tag : std::string()].push_back(p);
  for (auto& [tag, track] : tracks)
    std::stable_sort(track.begin(), track.end(),
                     [](const TrackPoint& a, const TrackPoint& b) { return a.t < b.t; });

  MatchResult result;
  for (const auto& e : estimates) {
    const double t = e.t + options.time_offset;
    if (!std::isfinite(t) || !std::isfinite(e.p.x()) || !std::isfinite(e.p.y())) {
      ++result.counts.non_finite;
      continue;
    }
    const auto track = tracks.find(tagged ? e.tag : std::string());
    if (track == tracks.end()) {
      ++result.counts.no_truth;
      continue;
    }
    const Interpolated truth_p = interpolate(track->second, t, options.max_gap);
    switch (truth_p.status) {
      case InterpStatus::kOutsideSpan:
        ++result.counts.outside_span;
        continue;
      case InterpStatus::kGap:
        ++result.counts.gap;
        continue;
      case InterpStatus::kOk:
        break;
    }
    ++result.counts.matched;
    result.points.push_back({t, e.tag, e.p, truth_p.p, e.cov, e.flags});
  }
  return result;
}

}  // namespace rtls::eval
