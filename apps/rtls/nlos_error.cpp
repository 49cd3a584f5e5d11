#include "nlos_error.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "rtls/io/channel_table_io.hpp"
#include "rtls/nlos/range_error.hpp"

namespace rtls::cli {
namespace {

nlos::ErrorSet error_set(const std::string& path, const nlos::FeatureList& features, double a) {
  io::Diagnostics diag = make_diagnostics(false);
  const auto rows = io::read_channel_table(path, diag);
  std::vector<nlos::ChannelReading> readings;
  std::vector<double> errors;
  for (const auto& r : rows) {
    readings.push_back(r.reading);
    errors.push_back(r.error);
  }
  nlos::SetProblems problems;
  auto set = nlos::make_error_set(readings, errors, features, a, &problems);
  if (problems.skipped > 0)
    std::cerr << fmt::format("rtls nlos: {}: {} rows skipped (first: {})\n", path, problems.skipped,
                             problems.first);
  if (set.rows() == 0)
    throw std::runtime_error(path + ": no row has an error (error or excess column) and every feature");
  return set;
}

struct Spread {
  double rmse = 0, mae = 0, mean = 0;
};
Spread spread(const std::vector<double>& r) {
  Spread s;
  for (double v : r) {
    s.rmse += v * v;
    s.mae += std::abs(v);
    s.mean += v;
  }
  const double n = static_cast<double>(std::max<size_t>(r.size(), 1));
  return {std::sqrt(s.rmse / n), s.mae / n, s.mean / n};
}

}  // namespace

int train_range_error_model(const std::string& data, const std::string& features, const std::string& out,
                            const nlos::TrainOptions& options, bool quiet) {
  nlos::FeatureList list;
  try {
    list = nlos::parse_feature_list(features);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--features: ") + e.what());
  }
  const auto set = error_set(data, list, nlos::kDatasetPowerConstant);
  const auto model = nlos::train_range_error(set, options);
  nlos::save_range_error_model(*model, out, fmt::format("{} ({} rows)", data, set.rows()));
  if (!quiet)
    std::cerr << fmt::format("rtls nlos: range-error model (features {}) on {} rows written to {}\n",
                             nlos::format_feature_list(set.features), set.rows(), out);
  return 0;
}

bool is_range_error_model(const std::string& path) {
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() && j.value("format", "") == "uwb-rtls range-error model";
}

int eval_range_error_model(const std::string& data, const std::string& path, bool json) {
  const auto model = nlos::load_range_error_model(path);
  const auto set = error_set(data, model->info().features, model->info().power_constant);
  const std::vector<double> p = model->predict_batch(set);
  std::vector<double> after(set.rows());
  for (size_t i = 0; i < set.rows(); ++i) after[i] = set.y[i] - p[i];
  const Spread b = spread(set.y), c = spread(after);
  if (json) {
    nlohmann::json j;
    j["what"] = path + " on " + data;
    j["rows"] = set.rows();
    j["before"] = {{"rmse", b.rmse}, {"mae", b.mae}, {"mean", b.mean}};
    j["after"] = {{"rmse", c.rmse}, {"mae", c.mae}, {"mean", c.mean}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format("{} on {}: {} rows\nrange error (m)      RMSE    MAE   mean\n", path, data,
                           set.rows());
  std::cout << fmt::format("before correction  {:6.3f} {:6.3f} {:+6.3f}\n", b.rmse, b.mae, b.mean);
  std::cout << fmt::format("after correction   {:6.3f} {:6.3f} {:+6.3f}\n", c.rmse, c.mae, c.mean);
  return 0;
}

}  // namespace rtls::cli
