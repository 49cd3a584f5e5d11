// rtls demo: the built-in fire-rescue site solved and summarised on the terminal. Blinks from the four
// test points of the paper's Table 4 are simulated (fibre-synchronised anchors, 25 ps TDC, arrival
// jitter), every blink is solved, and each point's fixes are compared with the truth and the CRLB.
#include <fmt/format.h>

#include <cmath>
#include <random>

#include "commands.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/sim/fire_rescue.hpp"
#include "rtls/sim/tdoa_blinks.hpp"
#include "rtls/solve/geometry.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls::cli {
namespace {

struct DemoArgs {
  int blinks = 20;
  double jitter_ps = 50.0;
  uint64_t seed = 1;
};

int run(const DemoArgs& a) {
  const sim::FireRescueSite site = sim::fire_rescue_site();
  sim::TdoaBlinkOptions blink;
  blink.arrival_jitter = a.jitter_ps * 1e-12;
  blink.tdc_resolution = site.tdc_resolution;
  std::mt19937_64 rng(a.seed);

  fmt::print(
      "uwb-rtls demo: fire-rescue site (Yang, Li, Pedrycz 2023), 3D TDOA, fibre-synchronised anchors\n");
  fmt::print("anchors:");
  for (const auto& an : site.anchors.all())
    fmt::print("  {} ({:.2f}, {:.2f}, {:.2f})", an.id, an.position.x(), an.position.y(), an.position.z());
  fmt::print(
      "\n         anchor 1 is the air anchor and the TDOA reference; building model: {} floors, {:.2f} m "
      "apart\n",
      site.floors, site.floor_spacing);
  fmt::print(
      "noise:   {:.0f} ps arrival jitter per anchor ({:.1f} mm), {:.0f} ps TDC; {} blinks per point, seed "
      "{}\n\n",
      a.jitter_ps, a.jitter_ps * 1e-12 * kSpeedOfLightVacuum * 1e3, site.tdc_resolution * 1e12, a.blinks,
      a.seed);

  const Method methods[] = {Method::kChan, Method::kGn, Method::kRobust};
  fmt::print("{:<20} {:<12} {:>26} {:>9} {:>9} {:>9} {:>8} {:>6}\n", "test point (m)", "method",
             "mean of fixes (m)", "|mean-p|", "RMSE", "CRLB", "floor", "fixes");
  double total_se[3] = {0, 0, 0};
  double total_bound2 = 0.0;
  int total_n[3] = {0, 0, 0}, failures = 0;
  for (const Vec3& p : site.test_points) {
    std::vector<Epoch> epochs;
    for (int k = 0; k < a.blinks; ++k)
      epochs.push_back(sim::tdoa_blink(site.anchors, p, 0.05 * k, blink, rng));
    const SolveOptions options;
    const auto q = evaluate_point(site.anchors, epochs.front().view(), p, options);
    const double bound = std::sqrt(q.geometry.cov.trace());
    total_bound2 += bound * bound;
    for (int mi = 0; mi < 3; ++mi) {
      Vec3 sum = Vec3::Zero();
      double se = 0.0;
      int n = 0;
      for (const auto& e : epochs) {
        const SolveResult r = solve(methods[mi], site.anchors, e.view(), options);
        if (!r.ok()) {
          ++failures;
          continue;
        }
        sum += r.p;
        se += (r.p - p).squaredNorm();
        ++n;
      }
      total_se[mi] += se;
      total_n[mi] += n;
      const Vec3 mean = sum / std::max(n, 1);
      const std::string label =
          mi == 0 ? fmt::format("({:.2f}, {:.2f}, {:.2f})", p.x(), p.y(), p.z()) : std::string();
      fmt::print("{:<20} {:<12} ({:7.3f}, {:7.3f}, {:7.3f}) {:9.4f} {:9.4f} {:9.4f} {:>4}/{:<3} {:>6}\n",
                 label, method_name(methods[mi]), mean.x(), mean.y(), mean.z(), (mean - p).norm(),
                 std::sqrt(se / n), bound, sim::floor_of(site, mean.z()), sim::floor_of(site, p.z()), n);
    }
  }
  const double bound_all = std::sqrt(total_bound2 / static_cast<double>(site.test_points.size()));
  fmt::print("\nsummary (all points):");
  for (int mi = 0; mi < 3; ++mi)
    fmt::print("  {} RMSE {:.4f} m ({:.2f}x CRLB)", method_name(methods[mi]),
               std::sqrt(total_se[mi] / total_n[mi]), std::sqrt(total_se[mi] / total_n[mi]) / bound_all);
  fmt::print(
      "\n         floor = estimated/true floor of the mean fix; CRLB = sqrt(trace) of the TDOA bound with "
      "the\n"
      "         common-reference covariance; chan falls back to the 4-anchor closed form (M = 4).\n");
  if (failures) fmt::print("         {} blinks could not be solved (see flags in `rtls solve`).\n", failures);
  return 0;
}

}  // namespace

void register_demo(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  auto* s = app.add_subcommand("demo", "Solve the built-in fire-rescue site and print a summary");
  s->add_option("--blinks", args->blinks, "Blinks per test point")->check(CLI::Range(1, 100000));
  s->add_option("--jitter-ps", args->jitter_ps, "Arrival jitter per anchor, ps (1 sigma)")
      ->check(CLI::NonNegativeNumber);
  s->add_option("--seed", args->seed, "Random seed");
  s->callback([args] { exit_code() = run(*args); });
}

}  // namespace rtls::cli
