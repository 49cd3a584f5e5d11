#include "rtls/io/eval_json.hpp"

#include <cmath>

#include "rtls/core/constants.hpp"

namespace rtls::io {

nlohmann::json stats_to_json(const eval::ErrorStats& s) {
  return {{"n", s.n},
          {"rmse_2d", s.rmse_2d},
          {"rmse_3d", s.rmse_3d},
          {"mean_3d", s.mean_3d},
          {"median_3d", s.median_3d},
          {"p90_3d", s.p90_3d},
          {"p95_3d", s.p95_3d},
          {"max_3d", s.max_3d},
          {"mrse", s.mrse}};
}

nlohmann::json eval_to_json(const eval::EvalReport& report) {
  nlohmann::json j = stats_to_json(report.pooled);
  j["dims"] = report.dims;
  j["skipped"] = {{"outside_span", report.counts.outside_span},
                  {"gap", report.counts.gap},
                  {"no_truth", report.counts.no_truth},
                  {"non_finite", report.counts.non_finite}};
  nlohmann::json tags = nlohmann::json::object();
  for (const auto& [tag, stats] : report.tags) tags[tag] = stats_to_json(stats);
  j["tags"] = std::move(tags);
  const eval::ConsistencyStats& c = report.consistency;
  j["consistency"] = {{"n", c.n},
                      {"coverage_95", c.coverage_95},
                      {"coverage_99", c.coverage_99},
                      {"mean_nees", c.mean_nees},
                      {"large_error", c.large_error},
                      {"large", c.large},
                      {"large_unflagged", c.large_unflagged}};
  return j;
}

nlohmann::json aligned_to_json(const eval::AlignedReport& aligned) {
  nlohmann::json j = eval_to_json(aligned.report);
  j.erase("consistency");  // the covariances were not rotated with the fit
  const Mat3& r = aligned.transform.rotation;
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({r(i, 0), r(i, 1), r(i, 2)});
  const Vec3& t = aligned.transform.translation;
  j["transform"] = {{"rotation", rows},
                    {"translation", {t.x(), t.y(), t.z()}},
                    {"yaw_deg", rad2deg(std::atan2(r(1, 0), r(0, 0)))}};
  return j;
}

}  // namespace rtls::io
