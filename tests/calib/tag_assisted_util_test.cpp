// Tag-assisted refinement on the real UTIL campaign 0425 (../shared/data/util-tdoa): anchors perturbed
// by 0.3 m, refined from the flights, scored against the survey (the survey and the Vicon truth are
// never inputs to the refinement).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstdlib>
#include <sstream>

#include "anchor_scoring.hpp"
#include "rtls/calib/tag_assisted.hpp"
#include "rtls/engine/epoch_grouping.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/importers.hpp"
#include "support/test_support.hpp"

namespace rtls::calib {
namespace {

std::filesystem::path util_dir() { return rtls::test::shared_data() / "util-tdoa"; }

std::vector<Epoch> load_flight(const std::string& stem, const AnchorSet& anchors) {
  io::Diagnostics diag;
  const auto records =
      io::read_measurements(util_dir() / (stem + ".tdoa.csv"), anchors, diag, io::Format::kUtilTdoa);
  return engine::group_epochs(records, diag, {0.1, engine::EpochTime::kMean});
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

double env(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::atof(v) : fallback;
}

// The sweep behind docs/calibration.md §3: settings from the environment, one line per seed.
//   RTLS_FLIGHTS=13,14 RTLS_SEEDS=1,2,3 RTLS_KAPPA=... build/bin/test_calib
//     --gtest_also_run_disabled_tests --gtest_filter='TagAssistedUtil.DISABLED_Sweep'
TEST(TagAssistedUtil, DISABLED_Sweep) {
  if (!std::filesystem::exists(util_dir() / "anchors.csv")) GTEST_SKIP() << "no UTIL data";
  io::Diagnostics diag;
  const AnchorSet survey = io::read_anchors(util_dir() / "anchors.csv", diag);
  const char* fl = std::getenv("RTLS_FLIGHTS");
  const char* sd = std::getenv("RTLS_SEEDS");
  std::vector<std::vector<Epoch>> flights;
  for (const std::string& f : split(fl != nullptr ? fl : "13")) flights.push_back(load_flight("0425-traj" + f, survey));
  TagAssistedOptions o;
  o.prior_sigma = env("RTLS_PRIOR", 0.3);
  o.noise.tdoa_sigma = env("RTLS_SIGMA", 0.15);
  o.noise.tdoa_noise = TdoaNoise::kIndependent;
  o.min_height = env("RTLS_MINH", 0.5);
  o.min_information = env("RTLS_KAPPA", 0);
  o.estimate_offsets = env("RTLS_OFFSETS", 0) > 0;
  o.offset_sigma = env("RTLS_OFFSET_SIGMA", 0);
  o.epoch_stride = static_cast<int>(env("RTLS_STRIDE", 1));
  o.smooth_sigma = env("RTLS_SMOOTH", 0);
  o.loss_scale = env("RTLS_LOSS", 2.0);
  double sb = 0, sa = 0, ss = 0;
  int n = 0;
  for (const std::string& s : split(sd != nullptr ? sd : "2021")) {
    const AnchorSet start = test::perturb(survey, 0.3, std::stoull(s));
    const TagAssistedResult r = refine_with_tag(start, flights, o);
    ASSERT_TRUE(r.ok) << r.message;
    const double before = test::rms_error(start, survey), after = test::rms_error(r.anchors, survey);
    const double shape = test::shape_error(r.anchors, survey);
    std::string ratios;
    for (double x : r.mode_ratio) ratios += fmt::format(" {:.3g}", x);
    std::printf("seed %s: %d epochs %d meas; anchors %.3f -> %.3f m, shape %.3f -> %.3f m; resid %.3f -> %.3f; kept %d; ratios%s\n",
                s.c_str(), r.epochs_used, r.measurements_used, before, after,
                test::shape_error(start, survey), shape, r.rms_before, r.rms_after, r.modes_kept,
                ratios.c_str());
    sb += before * before;
    sa += after * after;
    ss += shape * shape;
    ++n;
  }
  std::printf("RMS over %d seeds: anchors %.3f -> %.3f m, shape %.3f m\n", n, std::sqrt(sb / n),
              std::sqrt(sa / n), std::sqrt(ss / n));
}

}  // namespace
}  // namespace rtls::calib
