// Tag-assisted refinement on the real UTIL campaign 0425 (../shared/data/util-tdoa): anchors perturbed
// by 0.3 m, refined from the flights, scored against the survey (the survey and the Vicon truth are
// never inputs to the refinement).
#include <fmt/format.h>
#include <gtest/gtest.h>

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

// The acceptance check of the issue, on a flight not used to choose β (0.05 m was picked on traj13 and
// traj1): ten perturbations of 0.3 m; the RMS moves towards the survey (by 2–6 % on every flight of the
// campaign, docs) and no seed moves away by more than 5 mm.
// The unrestricted adjustment on the same data ends 0.7–1.2 m from the survey (docs/calibration.md).
TEST(TagAssistedUtil, HeldOutFlightMovesPerturbedAnchorsTowardsTheSurvey) {
  if (!std::filesystem::exists(util_dir() / "0425-traj17.tdoa.csv")) GTEST_SKIP() << "no UTIL data";
  io::Diagnostics diag;
  const AnchorSet survey = io::read_anchors(util_dir() / "anchors.csv", diag);
  const std::vector<std::vector<Epoch>> flights{load_flight("0425-traj17", survey)};
  TagAssistedOptions o;
  o.noise.tdoa_sigma = 0.15;
  o.noise.tdoa_noise = TdoaNoise::kIndependent;
  o.min_height = 0.5;  // the ground phase is unusable (README)
  o.systematic_error = 0.05;
  o.epoch_stride = 4;  // 4× faster; the figure is the same within 0.01 m (docs/calibration.md)
  double sb = 0, sa = 0, s0 = 0, ss = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const AnchorSet start = test::perturb(survey, 0.3, seed);
    const TagAssistedResult r = refine_with_tag(start, flights, o);
    ASSERT_TRUE(r.ok) << r.message;
    const double before = test::rms_error(start, survey), after = test::rms_error(r.anchors, survey);
    std::printf("traj17 seed %d: %d modes of %zu moved; anchors %.3f -> %.3f m\n", static_cast<int>(seed),
                r.modes_kept, r.mode_ratio.size(), before, after);
    EXPECT_LT(after, before + 0.005) << "seed " << seed;
    EXPECT_GE(r.modes_kept, 2);
    EXPECT_LE(r.modes_kept, 8);  // the circle measures a few modes, the prior keeps the rest
    // Held modes keep the prior's variance, so no anchor claims better than the data can give.
    for (const Mat3& c : r.anchor_cov) EXPECT_GT(c.trace(), 0.05 * 0.05);
    sb += before * before;
    sa += after * after;
    s0 += std::pow(test::shape_error(start, survey), 2);
    ss += std::pow(test::shape_error(r.anchors, survey), 2);
  }
  std::printf("traj17, 10 seeds: anchor RMS %.3f -> %.3f m, shape %.3f -> %.3f m\n", std::sqrt(sb / 10),
              std::sqrt(sa / 10), std::sqrt(s0 / 10), std::sqrt(ss / 10));
  EXPECT_LT(std::sqrt(sa / 10), 0.985 * std::sqrt(sb / 10));
  EXPECT_LT(ss, s0);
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
  for (const std::string& f : split(fl != nullptr ? fl : "13"))
    flights.push_back(load_flight("0425-traj" + f, survey));
  TagAssistedOptions o;
  o.prior_sigma = env("RTLS_PRIOR", 0.3);
  o.noise.tdoa_sigma = env("RTLS_SIGMA", 0.15);
  o.noise.tdoa_noise = TdoaNoise::kIndependent;
  o.min_height = env("RTLS_MINH", 0.5);
  o.systematic_error = env("RTLS_SYSTEMATIC", 0);
  o.height_sigma = env("RTLS_HEIGHT", 0);
  o.estimate_offsets = env("RTLS_OFFSETS", 0) > 0;
  o.offset_sigma = env("RTLS_OFFSET_SIGMA", 0);
  o.epoch_stride = static_cast<int>(env("RTLS_STRIDE", 1));
  o.smooth_sigma = env("RTLS_SMOOTH", 0);
  o.loss_scale = env("RTLS_LOSS", 2.0);
  double sb = 0, sa = 0, ss = 0, sc = 0, s0 = 0;
  std::vector<double> per(static_cast<size_t>(survey.size()), 0.0), per0 = per;
  int n = 0;
  for (const std::string& s : split(sd != nullptr ? sd : "2021")) {
    AnchorSet start = test::perturb(survey, env("RTLS_BY", 0.3), std::stoull(s));
    if (o.height_sigma > 0) {  // heights taped: the survey's within height_sigma
      std::mt19937_64 hr(std::stoull(s) + 1000);
      std::normal_distribution<double> hn(0.0, o.height_sigma);
      std::vector<Anchor> v;
      for (int i = 0; i < survey.size(); ++i) {
        Vec3 q = start.position(i);
        q.z() = survey.position(i).z() + hn(hr);
        v.push_back({survey[i].id, q, 0});
      }
      start = AnchorSet(std::move(v));
    }
    const TagAssistedResult r = refine_with_tag(start, flights, o);
    ASSERT_TRUE(r.ok) << r.message;
    const double before = test::rms_error(start, survey), after = test::rms_error(r.anchors, survey);
    const double shape = test::shape_error(r.anchors, survey);
    std::string ratios;
    for (size_t j = 0; j < r.mode_ratio.size(); ++j)
      ratios += fmt::format(" {:.3g}/{:.2f}", r.mode_ratio[j], r.mode_sensitivity[j]);
    std::printf(
        "seed %s: %d epochs %d meas; anchors %.3f -> %.3f m, shape %.3f -> %.3f m; resid %.3f -> %.3f; kept "
        "%d; ratios%s\n",
        s.c_str(), r.epochs_used, r.measurements_used, before, after, test::shape_error(start, survey), shape,
        r.rms_before, r.rms_after, r.modes_kept, ratios.c_str());
    if (env("RTLS_MODES", 0) > 0 && r.modes) {
      Eigen::VectorXd truth(24), sol(24);
      for (int i = 0; i < 8; ++i) {
        truth.segment<3>(3 * i) = (survey.position(i) - start.position(i)) / 0.3;
        sol.segment<3>(3 * i) = (r.anchors.position(i) - start.position(i)) / 0.3;
      }
      for (int j = 0; j < 24; ++j) {
        double zf = 0;
        std::string share;
        for (int i = 0; i < 8; ++i) {
          zf += std::pow(r.modes->basis(3 * i + 2, j), 2);
          share += fmt::format(" {:.2f}", r.modes->basis.col(j).segment<3>(3 * i).norm());
        }
        std::printf("  mode %2d ratio %9.3g  needed %+.3f  moved %+.3f  z-fraction %.2f  per-anchor%s\n", j,
                    r.modes->ratio[j], r.modes->basis.col(j).dot(truth), r.modes->basis.col(j).dot(sol), zf,
                    share.c_str());
      }
    }
    if (env("RTLS_VERBOSE", 0) > 0)
      for (int i = 0; i < survey.size(); ++i) {
        const Vec3 d = r.anchors.position(i) - survey.position(i);
        std::printf("  anchor %d: error %+.3f %+.3f %+.3f  offset %+.3f\n", i, d.x(), d.y(), d.z(),
                    r.offsets[static_cast<size_t>(i)]);
      }
    if (r.modes) {  // the best any move restricted to the kept modes could do (uses the survey: scoring only)
      Eigen::VectorXd need(3 * survey.size());
      for (int i = 0; i < survey.size(); ++i) need.segment<3>(3 * i) = survey.position(i) - start.position(i);
      const Eigen::VectorXd best = need - project_move(*r.modes, need, r.mode_moved);
      sc += best.squaredNorm() / survey.size();
    }
    const std::vector<double> pa = test::shape_errors(r.anchors, survey),
                              p0 = test::shape_errors(start, survey);
    for (size_t i = 0; i < pa.size(); ++i) {
      per[i] += pa[i] * pa[i];
      per0[i] += p0[i] * p0[i];
    }
    s0 += std::pow(test::shape_error(start, survey), 2);
    sb += before * before;
    sa += after * after;
    ss += shape * shape;
    ++n;
  }
  std::printf(
      "RMS over %d seeds: anchors %.3f -> %.3f m (best along the kept modes %.3f m), shape %.3f -> %.3f m\n",
      n, std::sqrt(sb / n), std::sqrt(sa / n), std::sqrt(sc / n), std::sqrt(s0 / n), std::sqrt(ss / n));
  std::printf("per-anchor shape error (RMS over seeds), before -> after:");
  for (size_t i = 0; i < per.size(); ++i)
    std::printf(" %zu: %.3f->%.3f", i, std::sqrt(per0[i] / n), std::sqrt(per[i] / n));
  std::printf("\n");
}

}  // namespace
}  // namespace rtls::calib
#include <ceres/ceres.h>

#include <fstream>
namespace rtls::calib {
namespace {
struct GtTdoa {
  Vec3 p;
  double d;
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    T db = T(0), da = T(0);
    for (int k = 0; k < 3; ++k) {
      db += (T(p[k]) - b[k]) * (T(p[k]) - b[k]);
      da += (T(p[k]) - a[k]) * (T(p[k]) - a[k]);
    }
    r[0] = (ceres::sqrt(db) - ceres::sqrt(da) - T(d)) / T(0.15);
    return true;
  }
};
TEST(TagAssistedUtil, DISABLED_GtPathDiagnostic) {
  io::Diagnostics diag;
  const AnchorSet survey = io::read_anchors(util_dir() / "anchors.csv", diag);
  const char* fl = std::getenv("RTLS_FLIGHTS");
  std::vector<std::array<double, 3>> a(8);
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 3; ++k) a[static_cast<size_t>(i)][static_cast<size_t>(k)] = survey.position(i)[k];
  ceres::Problem problem;
  double lx = env("RTLS_LEVER", 0.0908);
  for (const std::string& f : split(fl != nullptr ? fl : "13")) {
    std::ifstream g(util_dir() / ("0425-traj" + f + ".gt.csv"));
    std::string line;
    std::getline(g, line);
    std::vector<double> gt_t;
    std::vector<Vec3> gt_p;
    while (std::getline(g, line)) {
      double t, x, y, z;
      if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &x, &y, &z) == 4) {
        gt_t.push_back(t);
        gt_p.emplace_back(x, y, z + lx);
      }
    }
    const auto recs = io::read_measurements(util_dir() / ("0425-traj" + f + ".tdoa.csv"), survey, diag,
                                            io::Format::kUtilTdoa);
    size_t j = 0;
    for (const auto& r : recs) {
      const auto* t = std::get_if<TdoaMeas>(&r.meas);
      if (t == nullptr) continue;
      while (j + 1 < gt_t.size() && gt_t[j + 1] < r.t) ++j;
      if (j + 1 >= gt_t.size() || gt_t[j] > r.t) continue;
      const double w = (r.t - gt_t[j]) / (gt_t[j + 1] - gt_t[j]);
      const Vec3 p = (1 - w) * gt_p[j] + w * gt_p[j + 1];
      if (p.z() < 0.5) continue;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GtTdoa, 1, 3, 3>(new GtTdoa{p, t->ddiff}),
                               new ceres::CauchyLoss(2.0), a[static_cast<size_t>(t->anchor_a)].data(),
                               a[static_cast<size_t>(t->anchor_b)].data());
    }
  }
  problem.SetParameterBlockConstant(a[0].data());  // gauge not needed with a known path, but cheap
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary s;
  problem.SetParameterBlockVariable(a[0].data());
  ceres::Solve(opt, &problem, &s);
  for (int i = 0; i < 8; ++i) {
    const Vec3 d =
        Vec3(a[static_cast<size_t>(i)][0], a[static_cast<size_t>(i)][1], a[static_cast<size_t>(i)][2]) -
        survey.position(i);
    std::printf("gt-path anchor %d: error %+.3f %+.3f %+.3f\n", i, d.x(), d.y(), d.z());
  }
}
}  // namespace
}  // namespace rtls::calib
