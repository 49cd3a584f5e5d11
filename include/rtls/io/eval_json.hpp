// JSON form of evaluation results (`rtls eval` output). Lives in io so that eval depends on core
// only. NaN figures (no matched points) become null, as nlohmann::json writes non-finite numbers.
//   { "n", "rmse_2d", "rmse_3d", "mean_3d", "median_3d", "p90_3d", "p95_3d", "max_3d", "mrse",
//     "dims", "skipped": {"outside_span", "gap", "no_truth", "non_finite"},
//     "tags": { "<tag>": { "n", "rmse_2d", ..., "mrse" }, ... } }
#pragma once

#include <nlohmann/json.hpp>

#include "rtls/eval/align.hpp"
#include "rtls/eval/evaluate.hpp"
#include "rtls/eval/stats.hpp"

namespace rtls::io {

/// The nine statistics keys.
nlohmann::json stats_to_json(const eval::ErrorStats& stats);
/// Pooled keys at the top level, plus "dims", "skipped" and "tags".
nlohmann::json eval_to_json(const eval::EvalReport& report);
/// eval_to_json of the aligned report plus "transform": {"rotation": 3×3 rows, "translation", "yaw_deg"}.
nlohmann::json aligned_to_json(const eval::AlignedReport& aligned);

}  // namespace rtls::io
