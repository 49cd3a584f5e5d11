// An evaluation report a person looks at: for one or more estimate tracks against one truth track,
// PNG plots (top view with anchors, height over time with the site's floors, error CDF, per-axis
// error over time) drawn by gnuplot, a metrics table (eval stats) and one HTML page showing them.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/eval/evaluate.hpp"
#include "rtls/eval/track.hpp"

namespace rtls::report {

struct EstimateSet {
  std::string label;  ///< shown in legends and the table (e.g. the file name)
  std::vector<eval::TrackPoint> points;
};

struct ReportInput {
  std::string title = "uwb-rtls report";
  std::vector<EstimateSet> estimates;
  std::vector<eval::TrackPoint> truth;
  AnchorSet anchors;           ///< drawn in the top view when not empty
  std::vector<double> floors;  ///< floor heights, marked in the height plot
  eval::EvalOptions options;
};

struct ReportOutput {
  std::filesystem::path html;
  std::vector<std::filesystem::path> images;
  std::vector<eval::EvalReport> reports;  ///< one per estimate set, in order
};

/// Writes DIR/report.html, DIR/*.png and the plotted data (DIR/data/); throws ReportError if gnuplot
/// fails or an estimate set has no point matched to the truth.
ReportOutput write_report(const ReportInput& input, const std::filesystem::path& dir);

}  // namespace rtls::report
