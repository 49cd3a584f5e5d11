// N-sensor AoA fix: the point closest (least squares) to all arrival rays (aoa-uncertainty.md §2.3):
//   p = (Σ w_i (I − u_i u_iᵀ))⁻¹ Σ w_i (I − u_i u_iᵀ) s_i
// Pass 1 uses w_i = 1. Pass 2 re-weights with w_i = 1/(λ_i² σ_i²), λ_i = u_iᵀ(p₁ − s_i) the distance along
// ray i from pass 1 and σ_i the effective angular sigma: a ray's lateral error grows with λ_i·σ_i, so
// this is the approximate ML fix for unequal distances / angular noise (isotropic per ray).
// The normal matrix is symmetric positive semi-definite with eigenvalues in [0, Σw]; an eigenvalue
// ratio below kParallelThreshold/4 (all rays parallel) → kDegenerateGeometry. Any λ_i ≤ 0 (the fix lies
// behind a sensor) → kNoSolution. 2D mode: z fixed at H, x and y free.
// result.iterations = 2.
#include <Eigen/Eigenvalues>
#include <cmath>

#include "rtls/models/aoa_model.hpp"
#include "rtls/models/linear_system.hpp"
#include "rtls/solve/aoa_rays.hpp"
#include "rtls/solve/geometry.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls {
namespace {

constexpr double kMinLambda = 1e-3;  ///< m; floor of λ in the pass-2 weights

template <int D>
aoa::RaysFit solve_normal(const Eigen::Matrix<double, D, D>& n, const Eigen::Matrix<double, D, 1>& rhs,
                          Eigen::Matrix<double, D, 1>& x) {
  aoa::RaysFit out;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, D, D>> eig(n);
  const auto& ev = eig.eigenvalues();  // ascending
  if (eig.info() != Eigen::Success || !(ev(D - 1) > 0.0) ||
      !(ev(0) > 0.25 * aoa::kParallelThreshold * ev(D - 1))) {
    out.status = SolveStatus::kDegenerateGeometry;
    out.message = "AoA rays are (nearly) parallel: the position along them is unobservable";
    return out;
  }
  x = eig.eigenvectors() * (eig.eigenvectors().transpose() * rhs).cwiseQuotient(ev);
  return out;
}

}  // namespace

namespace aoa {

RaysFit rays_least_squares(std::span<const Vec3> origins, std::span<const Vec3> directions,
                           std::span<const double> weights, std::optional<double> fixed_height) {
  Mat3 n = Mat3::Zero();
  Vec3 rhs = Vec3::Zero();
  const size_t count = std::min({origins.size(), directions.size(), weights.size()});
  for (size_t i = 0; i < count; ++i) {
    const Vec3 u = directions[i].normalized();
    const Mat3 proj = Mat3::Identity() - u * u.transpose();
    n += weights[i] * proj;
    rhs += weights[i] * (proj * origins[i]);
  }
  RaysFit out;
  if (fixed_height) {
    // p = (q, H): Σ w M[0:2,0:2] q = Σ w M[0:2,:](s − H e_z).
    const double h = *fixed_height;
    const Vec2 rhs2 = rhs.head<2>() - n.topRightCorner<2, 1>() * h;
    Vec2 q;
    out = solve_normal<2>(n.topLeftCorner<2, 2>(), rhs2, q);
    if (out.status == SolveStatus::kOk) out.p = Vec3(q.x(), q.y(), h);
  } else {
    Vec3 p;
    out = solve_normal<3>(n, rhs, p);
    if (out.status == SolveStatus::kOk) out.p = p;
  }
  return out;
}

}  // namespace aoa

SolveResult solve_aoa_ls(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  if (auto bad = check_input(anchors, m, o)) return *bad;
  if (m.aoas.empty() && m.count() > 0)
    return failed(SolveStatus::kUnsupported, "aoa-ls takes AoAs (use ls / chan / gn for other kinds)");
  if (m.aoas.size() < 2) return failed(SolveStatus::kTooFewMeasurements, "aoa-ls needs at least two AoAs");

  const size_t n = m.aoas.size();
  std::array<Vec3, kMaxMeasurements> origins;
  std::array<Vec3, kMaxMeasurements> dirs;
  std::array<double, kMaxMeasurements> weights;
  for (size_t i = 0; i < n; ++i) {
    const AoaMeas& a = m.aoas[i];
    origins[i] = anchors.position(a.sensor);
    dirs[i] = models::aoa_direction(a.azimuth, a.elevation);
    weights[i] = 1.0;
  }
  const std::span<const Vec3> os(origins.data(), n);
  const std::span<const Vec3> ds(dirs.data(), n);
  const std::span<const double> ws(weights.data(), n);
  const char* behind =
      "the AoA fix lies behind a sensor (lambda <= 0): the angles do not fit the sensor layout";

  aoa::RaysFit fit = aoa::rays_least_squares(os, ds, ws, o.fixed_height);
  if (fit.status != SolveStatus::kOk) return failed(fit.status, fit.message);
  for (size_t i = 0; i < n; ++i) {
    const double lambda = dirs[i].dot(fit.p - origins[i]);
    if (!(lambda > 0.0)) return failed(SolveStatus::kNoSolution, behind);
    const AoaMeas& a = m.aoas[i];
    const double s = models::sigma_of(a, o.noise);
    const double l = std::max(lambda, kMinLambda);
    weights[i] = 1.0 / (l * l * s * s);
  }
  fit = aoa::rays_least_squares(os, ds, ws, o.fixed_height);
  if (fit.status != SolveStatus::kOk) return failed(fit.status, fit.message);
  for (size_t i = 0; i < n; ++i)
    if (!(dirs[i].dot(fit.p - origins[i]) > 0.0)) return failed(SolveStatus::kNoSolution, behind);
  if (!fit.p.allFinite()) return failed(SolveStatus::kNoSolution, "aoa-ls produced a non-finite position");

  SolveResult result;
  result.p = fit.p;
  const int offset = static_cast<int>(m.ranges.size() + m.tdoas.size());
  result.used = ((uint64_t{1} << n) - 1) << offset;
  result.iterations = 2;
  const MeasurementView aoas_only{{}, {}, m.aoas};
  finish_result(anchors, aoas_only, o, result);
  return result;
}

}  // namespace rtls
