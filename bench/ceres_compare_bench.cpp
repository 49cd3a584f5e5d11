// Side-by-side comparison of our Gauss–Newton with Ceres on identical TOA problems (Google Benchmark).
//
// Problems: sim::random_problems(kToa, n, --problems, seed) for n = 4, 8, 16 anchors. Model, for both:
// r_i = (range_i − ‖p − a_i‖)/σ_i (σ from models::sigma_of, as our whitener uses), minimise ½Σr².
// Start point, for both: our initial_guess() (closed-form ls), computed once outside the timed loops.
// Stopping rule: ours stops when ‖Δp‖ < tol = 1e-7 m or after 30 iterations. Ceres stops when
// ‖Δx‖ ≤ (‖x‖ + ptol)·ptol (parameter_tolerance); per fix ptol is set so that this bound equals tol at the
// start point (ptol² + ‖p0‖·ptol = tol), function_tolerance = gradient_tolerance = 0 (disabled),
// max_num_iterations = 30. Ceres tests the candidate step before accepting it (so it does not take the
// last, shorter-than-tol step; ours does): the two solutions differ by at most about tol.
// Ceres: trust-region Levenberg–Marquardt (its default minimizer), one thread, Eigen dense algebra.
//
// Benchmarks (one iteration = one fix; `n` = anchors):
//   ours/gn_given_start/n      solve_gn with options.initial = p0 (iteration + covariance/quality)
//   ours/gn_full/n             solve_gn as the engine calls it (its own initial_guess inside)
//   ours/initial_guess/n       initial_guess alone (what the start point costs)
//   ceres/<solver>/<jac>/build/n   a new ceres::Problem per fix (what a Ceres user pays per fix)
//   ceres/<solver>/analytic/reused/n  one Problem per layout; per fix only the measurement values the
//                              cost functions point to and the parameter block are overwritten
// with <solver> = dense_qr | dense_normal_cholesky and <jac> = analytic (SizedCostFunction<1,3>) | autodiff.
// Counters (from untimed passes over the batch, once per benchmark): max_dp_m = max ‖p − p_ours‖, iters =
// mean iterations (Ceres: successful + unsuccessful steps), nonconv = fraction not converged (Ceres:
// termination_type != CONVERGENCE), allocs_per_fix = heap allocations per fix (alloc_check.hpp).
// The reference p_ours is solve_gn from p0, so ours/gn_* report max_dp_m = 0 by construction.
//
// Extra flags (anywhere among the Google Benchmark ones): --problems=N (default 1000), --export=DIR writes
// DIR/toa_<n>.json (anchors, measurements, start points, our solutions) for tools/compare_scipy.py.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "alloc_check.hpp"
#include "rtls/models/linear_system.hpp"
#include "rtls/models/range_model.hpp"
#include "rtls/sim/random_problems.hpp"
#include "rtls/solve/solvers.hpp"

#if defined(RTLS_HAVE_CERES)
#include <ceres/ceres.h>
#endif

namespace {

constexpr uint64_t kSeed = 7;
constexpr int kSizes[] = {4, 8, 16};

/// One range measurement as both solvers see it.
struct Slot {
  double a[3];
  double range;
  double inv_sigma;
};

struct Case {
  int anchors = 0;
  rtls::sim::ProblemBatch batch;
  std::vector<rtls::MeasurementView> views;
  std::vector<std::vector<Slot>> slots;  ///< per problem
  std::vector<rtls::Vec3> p0;            ///< our initial_guess
  std::vector<rtls::Vec3> ours;          ///< solve_gn from p0
  std::vector<int> ours_iterations;
};

const rtls::SolveOptions kOptions;

std::vector<Case>& cases() {
  static std::vector<Case> all;
  return all;
}

void make_cases(int count) {
  for (const int n : kSizes) {
    Case c;
    c.anchors = n;
    c.batch = rtls::sim::random_problems(rtls::sim::MeasurementKind::kToa, n, count, kSeed);
    for (const auto& e : c.batch.epochs) {
      const rtls::MeasurementView m = e.view();
      c.views.push_back(m);
      std::vector<Slot> s;
      for (const auto& r : m.ranges) {
        const rtls::Vec3& a = c.batch.anchors.position(r.anchor);
        const double sigma = rtls::models::sigma_of(r, kOptions.noise);
        s.push_back({{a.x(), a.y(), a.z()}, r.range, 1.0 / sigma});
      }
      c.slots.push_back(std::move(s));
      const rtls::Vec3 p0 = rtls::initial_guess(c.batch.anchors, m, kOptions);
      rtls::SolveOptions o = kOptions;
      o.initial = p0;
      const rtls::SolveResult r = rtls::solve_gn(c.batch.anchors, m, o);
      c.p0.push_back(p0);
      c.ours.push_back(r.p);
      c.ours_iterations.push_back(r.iterations);
    }
    cases().push_back(std::move(c));
  }
}

const Case& case_for(int anchors) {
  for (const auto& c : cases())
    if (c.anchors == anchors) return c;
  std::abort();
}

bool export_cases(const std::string& dir) {
  for (const auto& c : cases()) {
    const std::string path = dir + "/toa_" + std::to_string(c.anchors) + ".json";
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) return false;
    std::fprintf(f, "{\"anchors\": %d, \"tolerance\": %.17g, \"max_iterations\": %d,\n\"problems\": [\n",
                 c.anchors, kOptions.tolerance, kOptions.max_iterations);
    for (size_t k = 0; k < c.slots.size(); ++k) {
      std::fprintf(f, "{\"a\": [");
      for (size_t i = 0; i < c.slots[k].size(); ++i) {
        const Slot& s = c.slots[k][i];
        std::fprintf(f, "%s[%.17g, %.17g, %.17g]", i ? ", " : "", s.a[0], s.a[1], s.a[2]);
      }
      std::fprintf(f, "], \"range\": [");
      for (size_t i = 0; i < c.slots[k].size(); ++i)
        std::fprintf(f, "%s%.17g", i ? ", " : "", c.slots[k][i].range);
      std::fprintf(f, "], \"sigma\": [");
      for (size_t i = 0; i < c.slots[k].size(); ++i)
        std::fprintf(f, "%s%.17g", i ? ", " : "", 1.0 / c.slots[k][i].inv_sigma);
      const rtls::Vec3& p0 = c.p0[k];
      const rtls::Vec3& p = c.ours[k];
      std::fprintf(
          f, "], \"p0\": [%.17g, %.17g, %.17g], \"ours\": [%.17g, %.17g, %.17g], \"iterations\": %d}%s\n",
          p0.x(), p0.y(), p0.z(), p.x(), p.y(), p.z(), c.ours_iterations[k],
          k + 1 < c.slots.size() ? "," : "");
    }
    std::fprintf(f, "]}\n");
    if (std::fclose(f) != 0) return false;
  }
  return true;
}

// ------------------------------------------------------------------------------------------ harness

using rtls::bench::allocations_per_call;

/// The untimed figures of one benchmark (agreement, iterations, allocations), computed on its first call
/// only: Google Benchmark calls the function several times while it sizes the iteration count.
struct Figures {
  double allocs_per_fix = 0.0;
  double iterations = -1.0;  ///< mean; < 0: not applicable
  double max_dp = -1.0;      ///< max ‖p − p_ours‖; < 0: not applicable
  double nonconverged = -1.0;
};

template <typename Compute>
const Figures& figures(const std::string& key, Compute&& compute) {
  static std::map<std::string, Figures> cache;
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, compute()).first;
  return it->second;
}

/// Times one_fix(k) round-robin over the batch and attaches the figures as counters.
template <typename OneFix>
void time_fixes(benchmark::State& state, size_t n, OneFix&& one_fix, const Figures& f) {
  size_t k = 0;
  for (auto _ : state) {
    one_fix(k);
    if (++k == n) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["allocs_per_fix"] = f.allocs_per_fix;
  if (f.iterations >= 0) state.counters["iters"] = f.iterations;
  if (f.max_dp >= 0) state.counters["max_dp_m"] = f.max_dp;
  if (f.nonconverged >= 0) state.counters["nonconv"] = f.nonconverged;
}

// ---------------------------------------------------------------------------------------------- ours

enum class Ours { kGivenStart, kFull, kInitialGuess };

void bench_ours(benchmark::State& state, const std::string& key, int anchors, Ours what) {
  const Case& c = case_for(anchors);
  const size_t n = c.views.size();
  rtls::SolveOptions o = kOptions;
  auto one_fix = [&](size_t k) {
    if (what == Ours::kInitialGuess) {
      rtls::Vec3 p = rtls::initial_guess(c.batch.anchors, c.views[k], kOptions);
      benchmark::DoNotOptimize(p);
    } else {
      if (what == Ours::kGivenStart) o.initial = c.p0[k];
      rtls::SolveResult r = rtls::solve_gn(c.batch.anchors, c.views[k], o);
      benchmark::DoNotOptimize(r);
    }
  };
  const Figures& f = figures(key, [&] {
    Figures out;
    if (what != Ours::kInitialGuess) {
      double iterations = 0.0, max_dp = 0.0, nonconv = 0.0;
      for (size_t k = 0; k < n; ++k) {
        rtls::SolveOptions ok = kOptions;
        if (what == Ours::kGivenStart) ok.initial = c.p0[k];
        const rtls::SolveResult r = rtls::solve_gn(c.batch.anchors, c.views[k], ok);
        iterations += r.iterations;
        max_dp = std::max(max_dp, (r.p - c.ours[k]).norm());
        if (!r.ok() || (r.flags & rtls::fix_flag::kNotConverged) != 0) nonconv += 1.0;
      }
      out.iterations = iterations / static_cast<double>(n);
      out.max_dp = max_dp;
      out.nonconverged = nonconv / static_cast<double>(n);
    }
    out.allocs_per_fix = allocations_per_call(n, one_fix);
    return out;
  });
  time_fixes(state, n, one_fix, f);
}

// --------------------------------------------------------------------------------------------- Ceres
#if defined(RTLS_HAVE_CERES)

inline void range_residual(const Slot& s, const double* p, double* residual, double* jacobian) {
  const double dx = p[0] - s.a[0], dy = p[1] - s.a[1], dz = p[2] - s.a[2];
  const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
  residual[0] = (s.range - d) * s.inv_sigma;
  if (jacobian != nullptr) {
    if (d < 1e-9) {  // as models::predict_range: undefined direction carries no information
      jacobian[0] = jacobian[1] = jacobian[2] = 0.0;
      residual[0] = 0.0;
      return;
    }
    const double k = -s.inv_sigma / d;
    jacobian[0] = k * dx;
    jacobian[1] = k * dy;
    jacobian[2] = k * dz;
  }
}

/// Analytic Jacobian, measurement held by value (a new cost function per measurement per fix).
class RangeCost final : public ceres::SizedCostFunction<1, 3> {
 public:
  explicit RangeCost(const Slot& s) : s_(s) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    range_residual(s_, parameters[0], residuals, jacobians != nullptr ? jacobians[0] : nullptr);
    return true;
  }

 private:
  Slot s_;
};

/// Analytic Jacobian reading the measurement through a pointer (the reused Problem).
class RangeCostRef final : public ceres::SizedCostFunction<1, 3> {
 public:
  explicit RangeCostRef(const Slot* s) : s_(s) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    range_residual(*s_, parameters[0], residuals, jacobians != nullptr ? jacobians[0] : nullptr);
    return true;
  }

 private:
  const Slot* s_;
};

/// The same residual for ceres::AutoDiffCostFunction<RangeFunctor, 1, 3>.
struct RangeFunctor {
  Slot s;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    const T dx = p[0] - s.a[0], dy = p[1] - s.a[1], dz = p[2] - s.a[2];
    residual[0] = (s.range - ceres::sqrt(dx * dx + dy * dy + dz * dz)) * s.inv_sigma;
    return true;
  }
};

enum class Jac { kAnalytic, kAutoDiff };

ceres::Solver::Options ceres_options(ceres::LinearSolverType solver) {
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = solver;
  o.max_num_iterations = kOptions.max_iterations;
  o.function_tolerance = 0.0;
  o.gradient_tolerance = 0.0;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

/// Ceres' relative parameter tolerance whose bound (‖x‖ + ptol)·ptol equals our absolute step tolerance.
double parameter_tolerance(const rtls::Vec3& x) {
  const double xn = x.norm(), tol = kOptions.tolerance;
  return 0.5 * (std::sqrt(xn * xn + 4.0 * tol) - xn);
}

/// Solves problem k with a new Problem (cost functions owned and deleted by it).
void ceres_build_solve(const Case& c, size_t k, Jac jac, ceres::Solver::Options& options, double* x,
                       ceres::Solver::Summary& summary) {
  x[0] = c.p0[k].x();
  x[1] = c.p0[k].y();
  x[2] = c.p0[k].z();
  options.parameter_tolerance = parameter_tolerance(c.p0[k]);
  ceres::Problem problem;
  for (const Slot& s : c.slots[k]) {
    if (jac == Jac::kAnalytic)
      problem.AddResidualBlock(new RangeCost(s), nullptr, x);
    else
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RangeFunctor, 1, 3>(new RangeFunctor{s}),
                               nullptr, x);
  }
  ceres::Solve(options, &problem, &summary);
}

/// A Problem built once; solve() overwrites the measurement slots and the parameter block.
class ReusedProblem {
 public:
  explicit ReusedProblem(size_t anchors) : slots_(anchors) {
    for (Slot& s : slots_) problem_.AddResidualBlock(new RangeCostRef(&s), nullptr, x_);
  }
  const double* solve(const Case& c, size_t k, ceres::Solver::Options& options,
                      ceres::Solver::Summary& summary) {
    for (size_t i = 0; i < slots_.size(); ++i) slots_[i] = c.slots[k][i];
    x_[0] = c.p0[k].x();
    x_[1] = c.p0[k].y();
    x_[2] = c.p0[k].z();
    options.parameter_tolerance = parameter_tolerance(c.p0[k]);
    ceres::Solve(options, &problem_, &summary);
    return x_;
  }

 private:
  std::vector<Slot> slots_;
  double x_[3] = {0.0, 0.0, 0.0};
  ceres::Problem problem_;
};

/// Agreement with our solutions, iterations, convergence and allocations of a Ceres setup.
template <typename SolveK>
Figures ceres_figures(const Case& c, SolveK&& solve_k) {
  const size_t n = c.views.size();
  Figures f;
  double iterations = 0.0, max_dp = 0.0, nonconv = 0.0;
  for (size_t k = 0; k < n; ++k) {
    ceres::Solver::Summary summary;
    const double* x = solve_k(k, summary);
    max_dp = std::max(max_dp, (rtls::Vec3(x[0], x[1], x[2]) - c.ours[k]).norm());
    iterations += summary.num_successful_steps + summary.num_unsuccessful_steps;
    if (summary.termination_type != ceres::CONVERGENCE) nonconv += 1.0;
  }
  f.iterations = iterations / static_cast<double>(n);
  f.max_dp = max_dp;
  f.nonconverged = nonconv / static_cast<double>(n);
  return f;
}

void bench_ceres_build(benchmark::State& state, const std::string& key, int anchors,
                       ceres::LinearSolverType solver, Jac jac) {
  const Case& c = case_for(anchors);
  const size_t n = c.views.size();
  ceres::Solver::Options options = ceres_options(solver);
  auto one_fix = [&](size_t k) {
    double x[3];
    ceres::Solver::Summary summary;
    ceres_build_solve(c, k, jac, options, x, summary);
    benchmark::DoNotOptimize(x);
  };
  const Figures& f = figures(key, [&] {
    double x[3];
    Figures out = ceres_figures(c, [&](size_t k, ceres::Solver::Summary& summary) -> const double* {
      ceres_build_solve(c, k, jac, options, x, summary);
      return x;
    });
    out.allocs_per_fix = allocations_per_call(n, one_fix);
    return out;
  });
  time_fixes(state, n, one_fix, f);
}

void bench_ceres_reused(benchmark::State& state, const std::string& key, int anchors,
                        ceres::LinearSolverType solver) {
  const Case& c = case_for(anchors);
  const size_t n = c.views.size();
  ceres::Solver::Options options = ceres_options(solver);
  ceres::Solver::Summary summary;
  ReusedProblem problem(c.slots.front().size());
  auto one_fix = [&](size_t k) {
    const double* x = problem.solve(c, k, options, summary);
    benchmark::DoNotOptimize(x);
  };
  const Figures& f = figures(key, [&] {
    Figures out = ceres_figures(
        c, [&](size_t k, ceres::Solver::Summary& s) { return problem.solve(c, k, options, s); });
    out.allocs_per_fix = allocations_per_call(n, one_fix);
    return out;
  });
  time_fixes(state, n, one_fix, f);
}

#endif  // RTLS_HAVE_CERES

template <typename F, typename... Args>
void add(const std::string& name, F f, Args... args) {
  benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& s) { f(s, name, args...); });
}

void register_all() {
  for (const int n : kSizes) {
    std::string s = "/";  // (not "/" + to_string: GCC 12 -O3 reports a false -Wrestrict there)
    s += std::to_string(n);
    add("ours/gn_given_start" + s, bench_ours, n, Ours::kGivenStart);
    add("ours/gn_full" + s, bench_ours, n, Ours::kFull);
    add("ours/initial_guess" + s, bench_ours, n, Ours::kInitialGuess);
#if defined(RTLS_HAVE_CERES)
    const std::pair<const char*, ceres::LinearSolverType> solvers[] = {
        {"dense_qr", ceres::DENSE_QR}, {"dense_normal_cholesky", ceres::DENSE_NORMAL_CHOLESKY}};
    for (const auto& [name, solver] : solvers) {
      const std::string base = std::string("ceres/") + name;
      add(base + "/analytic/build" + s, bench_ceres_build, n, solver, Jac::kAnalytic);
      add(base + "/autodiff/build" + s, bench_ceres_build, n, solver, Jac::kAutoDiff);
      add(base + "/analytic/reused" + s, bench_ceres_reused, n, solver);
    }
#endif
  }
}

}  // namespace

int main(int argc, char** argv) {
  int count = 1000;
  std::string export_dir;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.starts_with("--problems="))
      count = std::atoi(argv[i] + 11);
    else if (arg.starts_with("--export="))
      export_dir = std::string(arg.substr(9));
    else
      argv[kept++] = argv[i];
  }
  argc = kept;
  if (count < 1) {
    std::fprintf(stderr, "--problems must be positive\n");
    return 2;
  }
#if !defined(RTLS_HAVE_CERES)
  std::fprintf(stderr, "note: built without Ceres; only our solver is timed\n");
#endif
  if (!rtls::bench::heap_counter_works()) std::fprintf(stderr, "warning: heap allocation counter inactive\n");
  make_cases(count);
  if (!export_dir.empty() && !export_cases(export_dir)) {
    std::fprintf(stderr, "cannot write the problems to %s\n", export_dir.c_str());
    return 1;
  }
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
