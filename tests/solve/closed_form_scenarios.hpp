// Scenes and helpers for the closed-form solver tests: anchor layouts from the reference documents,
// exact measurements of a point, random rotations, the TDOA CRLB and Monte-Carlo statistics.
// Header-only; heap use is fine here (tests only).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/models/aoa_model.hpp"

#ifdef EIGEN_RUNTIME_NO_MALLOC
#define RTLS_CF_NO_MALLOC_CHECK 1
#else
#define RTLS_CF_NO_MALLOC_CHECK 0
#endif

namespace rtls::test::cf {

inline AnchorSet make_anchors(const std::vector<Vec3>& positions) {
  std::vector<Anchor> anchors;
  for (size_t i = 0; i < positions.size(); ++i)
    anchors.push_back({"A" + std::to_string(i + 1), positions[i], 0.0});
  return AnchorSet(std::move(anchors));
}

/// Exact ranges from p to the anchors with the given indices (all anchors when empty).
inline std::vector<RangeMeas> ranges_to(const AnchorSet& anchors, const Vec3& p,
                                        std::vector<int> which = {}) {
  if (which.empty())
    for (int i = 0; i < anchors.size(); ++i) which.push_back(i);
  std::vector<RangeMeas> out;
  for (int i : which) out.push_back({i, (p - anchors.position(i)).norm(), 0.0, 1.0, kNaN});
  return out;
}

/// Exact TDOAs ddiff(A = ref, B = i) = |p − a_i| − |p − a_ref| for every other anchor (or `which`).
inline std::vector<TdoaMeas> tdoas_to(const AnchorSet& anchors, const Vec3& p, int ref = 0,
                                      std::vector<int> which = {}) {
  if (which.empty())
    for (int i = 0; i < anchors.size(); ++i)
      if (i != ref) which.push_back(i);
  std::vector<TdoaMeas> out;
  const double r_ref = (p - anchors.position(ref)).norm();
  for (int i : which) out.push_back({ref, i, (p - anchors.position(i)).norm() - r_ref, 0.0, 1.0, kNaN});
  return out;
}

/// Exact AoAs of p at the given sensors.
inline std::vector<AoaMeas> aoas_to(const AnchorSet& anchors, const Vec3& p,
                                    const std::vector<int>& sensors) {
  std::vector<AoaMeas> out;
  for (int s : sensors) {
    const Vec2 v = models::predict_aoa(p, anchors.position(s)).value;
    out.push_back({s, v(0), v(1), 0.0, 1.0, kNaN});
  }
  return out;
}

inline MeasurementView view(const std::vector<RangeMeas>& r) { return {r, {}, {}}; }
inline MeasurementView view(const std::vector<TdoaMeas>& t) { return {{}, t, {}}; }
inline MeasurementView view(const std::vector<AoaMeas>& a) { return {{}, {}, a}; }

// --- tdoa-wls-crlb-autopositioning.md §0.1: the assumed fire-rescue geometry and the four test points.
inline std::vector<Vec3> fire_rescue_anchors(bool with_a5) {
  std::vector<Vec3> a = {{0, 0, 2.85}, {0, 4, 0.50}, {4, 4, 0.50}, {4, 0, 0.50}};
  if (with_a5) a.push_back({2, 2, 2.85});
  return a;
}
inline const std::array<Vec3, 4> kFireRescuePoints = {Vec3(1.50, 1.40, 0.80), Vec3(2.60, 2.80, 1.20),
                                                      Vec3(1.90, 2.10, 1.60), Vec3(1.30, 1.70, 1.80)};

// --- aoa-uncertainty.md Table 1: location sensors A, B, C, D.
inline std::vector<Vec3> aoa_simulation_sensors() {
  return {{11.00, 7.50, 4.00}, {0.00, 7.50, 4.00}, {0.00, 0.00, 3.00}, {11.00, 0.00, 3.00}};
}
inline std::vector<Vec3> aoa_lecture_hall_sensors() {
  return {{11.03, 7.42, 3.88}, {0.17, 7.38, 3.89}, {0.17, 0.17, 3.01}, {11.00, 0.17, 2.92}};
}
inline const Vec3 kLectureHallCalibration(5.59, 3.96, 1.06);

// --- positioning-algorithms.md §13: CITrack-like coplanar anchors (x, y only).
inline std::vector<Vec3> citrack_anchors(double height) {
  return {{0, 0, height}, {5.77, 0, height}, {5.55, 5.69, height}, {0, 5.65, height}};
}

inline Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::Quaterniond q(n01(rng), n01(rng), n01(rng), n01(rng));
  q.normalize();
  return q.toRotationMatrix();
}

/// sqrt(tr((Jᵀ Q⁻¹ J)⁻¹)) for TDOAs against `ref` with per-arrival noise σ: Q = σ²(I + 11ᵀ),
/// J rows (u_i − u_ref)ᵀ, u_x = (p − x)/‖p − x‖ (tdoa-wls-crlb-autopositioning.md §4.1).
inline double tdoa_crlb(const AnchorSet& anchors, const Vec3& p, double sigma_arrival, int ref = 0) {
  const int m = anchors.size() - 1;
  Eigen::MatrixXd j(m, 3);
  const Vec3 u_ref = (p - anchors.position(ref)).normalized();
  int row = 0;
  for (int i = 0; i < anchors.size(); ++i)
    if (i != ref) j.row(row++) = ((p - anchors.position(i)).normalized() - u_ref).transpose();
  const Eigen::MatrixXd q =
      sigma_arrival * sigma_arrival * (Eigen::MatrixXd::Identity(m, m) + Eigen::MatrixXd::Ones(m, m));
  const Mat3 f = j.transpose() * q.ldlt().solve(j);
  return std::sqrt(f.inverse().trace());
}

/// sqrt(tr((Jᵀ J)⁻¹))·σ for ranges to the given anchors (equal σ).
inline double range_crlb(const std::vector<Vec3>& anchors, const Vec3& p, double sigma) {
  Mat3 f = Mat3::Zero();
  for (const Vec3& a : anchors) {
    const Vec3 u = (p - a).normalized();
    f += u * u.transpose();
  }
  return sigma * std::sqrt(f.inverse().trace());
}

/// Running error statistics of a Monte-Carlo run.
struct ErrorStats {
  int n = 0;
  double sum_sq = 0.0;
  double max = 0.0;
  Vec3 sum = Vec3::Zero();
  void add(const Vec3& err) {
    ++n;
    sum_sq += err.squaredNorm();
    sum += err;
    max = std::max(max, err.norm());
  }
  double rmse() const { return std::sqrt(sum_sq / n); }
  Vec3 bias() const { return sum / n; }
};

}  // namespace rtls::test::cf
