// Closed-form AoA geometry on arrival rays s + λ·u (aoa-uncertainty.md §2.2–2.3), exposed for tests.
// u = models::aoa_direction(azimuth, elevation) = (sinφ cosθ, sinφ sinθ, cosφ), φ from +Z.
#pragma once

#include <optional>
#include <span>

#include "rtls/core/types.hpp"
#include "rtls/solve/result.hpp"

namespace rtls::aoa {

/// Rays whose D = ac − b² is below this fraction of ac (sin² of the angle between them) are parallel.
inline constexpr double kParallelThreshold = 1e-10;

struct RayMidpoint {
  SolveStatus status = SolveStatus::kOk;  ///< kOk, kDegenerateGeometry (parallel) or kNoSolution (behind)
  const char* message = "";
  Vec3 p = nan_vec3();     ///< midpoint of the common perpendicular ½(T_A + T_B)
  double lambda_a = kNaN;  ///< T_A = a + λ_A u
  double lambda_b = kNaN;  ///< T_B = b + λ_B v
  double gap = kNaN;       ///< ‖T_A − T_B‖, a per-fix quality indicator
};

/// Closed form: w0 = a − b, (a, b, c, d, e) = (u·u, u·v, v·v, u·w0, v·w0), D = ac − b²,
/// λ_A = (b·e − c·d)/D, λ_B = (a·e − b·d)/D. λ ≤ 0 (behind a sensor) → kNoSolution, with p still filled.
RayMidpoint ray_midpoint(const Vec3& a, const Vec3& u, const Vec3& b, const Vec3& v);

struct RaysFit {
  SolveStatus status = SolveStatus::kOk;  ///< kOk or kDegenerateGeometry (all rays parallel)
  const char* message = "";
  Vec3 p = nan_vec3();
};

/// The point minimising Σ w_i ‖(I − u_i u_iᵀ)(p − s_i)‖² (u_i unit), i.e.
/// p = (Σ w_i (I − u_i u_iᵀ))⁻¹ Σ w_i (I − u_i u_iᵀ) s_i; with fixed_height = H only x, y are free (z = H).
/// For two rays and equal weights this is the midpoint of the common perpendicular.
RaysFit rays_least_squares(std::span<const Vec3> origins, std::span<const Vec3> directions,
                           std::span<const double> weights,
                           std::optional<double> fixed_height = std::nullopt);

}  // namespace rtls::aoa
