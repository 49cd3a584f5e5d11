// Rigid alignment of estimates onto truth, for "aligned" figures reported beside the raw ones. The
// Bielefeld scripts register the reference onto the estimate (ICP) before measuring errors, which
// removes any common offset and rotation (frame error, anchor-survey error); this reproduces that
// with known correspondences so that both kinds of figure can be compared honestly.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "rtls/core/types.hpp"
#include "rtls/eval/evaluate.hpp"
#include "rtls/eval/match.hpp"

namespace rtls::eval {

struct RigidTransform {
  Mat3 rotation = Mat3::Identity();
  Vec3 translation = Vec3::Zero();

  Vec3 apply(const Vec3& p) const { return rotation * p + translation; }
};

enum class AlignMode : uint8_t {
  k3d,   ///< any proper rotation (Kabsch / Umeyama without scale) + 3-D translation
  kYaw,  ///< rotation about z only + translation (tz = mean z difference, 0 if z is not finite)
};

/// The rigid T minimising Σ |T(src_i) − dst_i|², det R = +1. std::nullopt if the spans differ in
/// length or have fewer than 3 (k3d) / 2 (kYaw) points. kYaw uses only x, y for the rotation.
std::optional<RigidTransform> fit_rigid(std::span<const Vec3> src, std::span<const Vec3> dst, AlignMode mode);

struct AlignedReport {
  RigidTransform transform;  ///< estimate frame → truth frame
  EvalReport report;         ///< scores of the transformed estimates
};

/// One transform fitted over all points (estimates → truth), applied to every estimate, then scored
/// like score(). dims 2 always aligns with kYaw.
std::optional<AlignedReport> evaluate_aligned(std::span<const MatchedPoint> points, AlignMode mode, int dims);

}  // namespace rtls::eval
