#include "rtls/eval/evaluate.hpp"

#include <cmath>
#include <vector>

namespace rtls::eval {
namespace {

bool finite_z(const MatchedPoint& p) { return std::isfinite(p.estimate.z()) && std::isfinite(p.truth.z()); }

Vec3 error_of(const MatchedPoint& p, int dims) {
  Vec3 e = p.estimate - p.truth;
  if (dims == 2) e.z() = 0.0;
  return e;
}

}  // namespace

int auto_dims(std::span<const MatchedPoint> points) {
  for (const auto& p : points)
    if (!finite_z(p)) return 2;
  return 3;
}

EvalReport score(std::span<const MatchedPoint> points, int dims) {
  EvalReport report;
  report.dims = dims;
  report.counts.matched = static_cast<int>(points.size());
  std::vector<Vec3> all;
  std::map<std::string, std::vector<Vec3>> per_tag;
  all.reserve(points.size());
  for (const auto& p : points) {
    const Vec3 e = error_of(p, dims);
    all.push_back(e);
    per_tag[p.tag].push_back(e);
  }
  report.pooled = error_stats(all);
  report.consistency = consistency(points, dims);
  for (const auto& [tag, errors] : per_tag) report.tags[tag] = error_stats(errors);
  // In 2-D every statistic is of the horizontal error; a 3-D RMSE was not measured, so none is
  // reported (it would only repeat rmse_2d).
  if (dims == 2) {
    report.pooled.rmse_3d = kNaN;
    for (auto& [tag, s] : report.tags) s.rmse_3d = kNaN;
  }
  return report;
}

EvalReport evaluate(std::span<const TrackPoint> estimates, std::span<const TrackPoint> truth,
                    const EvalOptions& options) {
  MatchResult matched = match_to_truth(estimates, truth, options.match);
  int dims = 3;
  if (options.dims == Dims::k2d) dims = 2;
  if (options.dims == Dims::kAuto) dims = auto_dims(matched.points);
  if (options.dims == Dims::k3d) {
    std::vector<MatchedPoint> kept;
    kept.reserve(matched.points.size());
    for (auto& p : matched.points) {
      if (finite_z(p)) {
        kept.push_back(std::move(p));
      } else {
        --matched.counts.matched;
        ++matched.counts.non_finite;
      }
    }
    matched.points = std::move(kept);
  }
  EvalReport report = score(matched.points, dims);
  report.counts = matched.counts;
  return report;
}

}  // namespace rtls::eval
