// rtls bench solve: times one solver alone on generated problems (fixed seed).
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rtls/core/method_names.hpp"
#include "rtls/sim/random_problems.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls::cli {
namespace {

struct BenchArgs {
  std::string method = "gn";
  std::string kind;
  int anchors = 8;
  int count = 10000;
  uint64_t seed = 1;
  bool json = false;
};

sim::MeasurementKind default_kind(Method m) {
  switch (m) {
    case Method::kChan:
    case Method::kTdoaClosed:
      return sim::MeasurementKind::kTdoa;
    case Method::kAoaMidpoint:
    case Method::kAoaLs:
      return sim::MeasurementKind::kAoa;
    default:
      return sim::MeasurementKind::kToa;
  }
}

int run(const BenchArgs& a) {
  const auto method = method_from_name(a.method);
  if (!method)
    throw std::runtime_error("unknown method '" + a.method + "' (one of: " + method_list(true) + ")");
  sim::MeasurementKind kind = default_kind(*method);
  if (a.kind == "toa")
    kind = sim::MeasurementKind::kToa;
  else if (a.kind == "tdoa")
    kind = sim::MeasurementKind::kTdoa;
  else if (a.kind == "aoa")
    kind = sim::MeasurementKind::kAoa;
  else if (!a.kind.empty())
    throw std::runtime_error("--kind must be toa, tdoa or aoa");
  const auto batch = sim::random_problems(kind, a.anchors, a.count, a.seed);
  const SolveOptions options;
  using clock = std::chrono::steady_clock;
  int failures = 0;
  double se = 0.0;
  // One untimed pass for the accuracy figures, then timed passes until at least 0.3 s have elapsed.
  for (size_t i = 0; i < batch.epochs.size(); ++i) {
    const SolveResult r = solve(*method, batch.anchors, batch.epochs[i].view(), options);
    if (!r.ok())
      ++failures;
    else
      se += (r.p - batch.truth[i]).squaredNorm();
  }
  long solved = 0;
  double checksum = 0.0;
  const auto t0 = clock::now();
  double elapsed = 0.0;
  do {
    for (const auto& e : batch.epochs) checksum += solve(*method, batch.anchors, e.view(), options).p.x();
    solved += static_cast<long>(batch.epochs.size());
    elapsed = std::chrono::duration<double>(clock::now() - t0).count();
  } while (elapsed < 0.3);
  const double rate = static_cast<double>(solved) / elapsed;
  const double rmse = std::sqrt(se / std::max(1, a.count - failures));
  if (a.json) {
    nlohmann::json j = {{"method", a.method},
                        {"anchors", a.anchors},
                        {"fixes_per_s", rate},
                        {"count", a.count},
                        {"failures", failures},
                        {"rmse_3d", rmse},
                        {"checksum_ignore", std::isfinite(checksum) ? 0 : 1}};
    fmt::print("{}\n", j.dump());
  } else {
    fmt::print("{} with {} anchors: {:.0f} fixes/s ({:.2f} us per fix), {} failures of {}, RMSE {:.4f} m\n",
               a.method, a.anchors, rate, 1e6 / rate, failures, a.count, rmse);
  }
  return 0;
}

}  // namespace

void register_bench(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Time the engine's parts");
  bench->require_subcommand(1);
  auto args = std::make_shared<BenchArgs>();
  auto* s = bench->add_subcommand("solve", "Fixes per second of one solver on generated problems");
  s->add_option("--method", args->method, "Solver name")->required();
  s->add_option("--anchors", args->anchors, "Number of anchors (3..48)")->check(CLI::Range(3, 48));
  s->add_option("--n", args->count, "Number of generated problems")->check(CLI::PositiveNumber);
  s->add_option("--kind", args->kind, "Measurements: toa, tdoa or aoa (default: what the method takes)");
  s->add_option("--seed", args->seed, "Random seed");
  s->add_flag("--json", args->json, "Print one JSON object");
  s->callback([args] { exit_code() = run(*args); });
}

}  // namespace rtls::cli
