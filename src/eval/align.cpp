#include "rtls/eval/align.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <vector>

namespace rtls::eval {
namespace {

RigidTransform fit_3d(std::span<const Vec3> src, std::span<const Vec3> dst) {
  const double n = static_cast<double>(src.size());
  Vec3 cs = Vec3::Zero();
  Vec3 cd = Vec3::Zero();
  for (size_t i = 0; i < src.size(); ++i) {
    cs += src[i];
    cd += dst[i];
  }
  cs /= n;
  cd /= n;
  Mat3 h = Mat3::Zero();
  for (size_t i = 0; i < src.size(); ++i) h += (src[i] - cs) * (dst[i] - cd).transpose();
  const Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3 u = svd.matrixU();
  const Mat3 v = svd.matrixV();
  Mat3 d = Mat3::Identity();
  if ((v * u.transpose()).determinant() < 0.0) d(2, 2) = -1.0;  // reflection → proper rotation
  RigidTransform t;
  t.rotation = v * d * u.transpose();
  t.translation = cd - t.rotation * cs;
  return t;
}

RigidTransform fit_yaw(std::span<const Vec3> src, std::span<const Vec3> dst) {
  const double n = static_cast<double>(src.size());
  Vec2 cs = Vec2::Zero();
  Vec2 cd = Vec2::Zero();
  double dz = 0.0;
  bool z_ok = true;
  for (size_t i = 0; i < src.size(); ++i) {
    cs += src[i].head<2>();
    cd += dst[i].head<2>();
    const double diff = dst[i].z() - src[i].z();
    if (std::isfinite(diff))
      dz += diff;
    else
      z_ok = false;
  }
  cs /= n;
  cd /= n;
  double dot = 0.0;
  double cross = 0.0;
  for (size_t i = 0; i < src.size(); ++i) {
    const Vec2 a = src[i].head<2>() - cs;
    const Vec2 b = dst[i].head<2>() - cd;
    dot += a.dot(b);
    cross += a.x() * b.y() - a.y() * b.x();
  }
  const double yaw = std::atan2(cross, dot);
  RigidTransform t;
  t.rotation << std::cos(yaw), -std::sin(yaw), 0.0, std::sin(yaw), std::cos(yaw), 0.0, 0.0, 0.0, 1.0;
  const Vec2 txy = cd - t.rotation.topLeftCorner<2, 2>() * cs;
  t.translation = {txy.x(), txy.y(), z_ok ? dz / n : 0.0};
  return t;
}

}  // namespace

std::optional<RigidTransform> fit_rigid(std::span<const Vec3> src, std::span<const Vec3> dst,
                                        AlignMode mode) {
  const size_t min_points = mode == AlignMode::k3d ? 3 : 2;
  if (src.size() != dst.size() || src.size() < min_points) return std::nullopt;
  return mode == AlignMode::k3d ? fit_3d(src, dst) : fit_yaw(src, dst);
}

std::optional<AlignedReport> evaluate_aligned(std::span<const MatchedPoint> points, AlignMode mode,
                                              int dims) {
  if (dims == 2) mode = AlignMode::kYaw;
  std::vector<Vec3> src;
  std::vector<Vec3> dst;
  src.reserve(points.size());
  dst.reserve(points.size());
  for (const auto& p : points) {
    src.push_back(p.estimate);
    dst.push_back(p.truth);
  }
  const auto transform = fit_rigid(src, dst, mode);
  if (!transform) return std::nullopt;
  std::vector<MatchedPoint> moved(points.begin(), points.end());
  for (auto& p : moved) {
    // A 2-D estimate keeps its unknown z; x, y are rotated with z taken as 0 (kYaw: no coupling).
    const bool has_z = std::isfinite(p.estimate.z());
    const Vec3 q = transform->apply({p.estimate.x(), p.estimate.y(), has_z ? p.estimate.z() : 0.0});
    p.estimate = {q.x(), q.y(), has_z ? q.z() : kNaN};
  }
  return AlignedReport{*transform, score(moved, dims)};
}

}  // namespace rtls::eval
