#include "rtls/eval/consistency.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "rtls/core/fix.hpp"

namespace rtls::eval {
namespace {

// χ² quantiles for 2 and 3 degrees of freedom.
constexpr double kChi2_95[2] = {5.991464547107979, 7.814727903251178};
constexpr double kChi2_99[2] = {9.210340371976184, 11.344866730144373};

// eᵀ P⁻¹ e of the first d components; +inf when P is not positive definite.
double nees(const MatchedPoint& p, int d) {
  const Vec3 e = p.estimate - p.truth;
  if (d == 2) {
    const Eigen::LLT<Eigen::Matrix2d> llt(p.cov.topLeftCorner<2, 2>());
    if (llt.info() != Eigen::Success) return INFINITY;
    const Eigen::Vector2d e2 = e.head<2>();
    return e2.dot(llt.solve(e2));
  }
  const Eigen::LLT<Mat3> llt(p.cov);
  if (llt.info() != Eigen::Success) return INFINITY;
  return e.dot(llt.solve(e));
}

}  // namespace

ConsistencyStats consistency(std::span<const MatchedPoint> points, int dims, double large_error) {
  ConsistencyStats s;
  s.large_error = large_error;
  const int d = dims == 2 ? 2 : 3;
  int in95 = 0, in99 = 0, finite_nees = 0;
  double sum = 0.0;
  for (const auto& p : points) {
    Vec3 e = p.estimate - p.truth;
    if (d == 2) e.z() = 0.0;
    if (e.norm() > large_error) {
      ++s.large;
      if ((p.flags & fix_flag::kSuspect) == 0) ++s.large_unflagged;
    }
    if (!p.cov.topLeftCorner(d, d).allFinite()) continue;
    ++s.n;
    const double q = nees(p, d);
    in95 += q <= kChi2_95[d - 2];
    in99 += q <= kChi2_99[d - 2];
    if (std::isfinite(q)) {
      sum += q;
      ++finite_nees;
    }
  }
  if (s.n > 0) {
    s.coverage_95 = static_cast<double>(in95) / s.n;
    s.coverage_99 = static_cast<double>(in99) / s.n;
  }
  if (finite_nees > 0) s.mean_nees = sum / finite_nees / d;
  return s;
}

}  // namespace rtls::eval
