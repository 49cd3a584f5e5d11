#include "rtls/sim/obstacles.hpp"

#include <algorithm>
#include <cmath>

#include "rtls/core/constants.hpp"

namespace rtls::sim {

Box box_at(const Box& box, double t) {
  if (box.motion_period <= 0.0) return box;
  Box b = box;
  const Vec3 shift = box.motion_amplitude * std::sin(2.0 * kPi * t / box.motion_period);
  b.min += shift;
  b.max += shift;
  return b;
}

BoxChord segment_box_chord(const Vec3& a, const Vec3& b, const Vec3& lo, const Vec3& hi) {
  const Vec3 d = b - a;
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d(i)) < 1e-15) {
      if (a(i) < lo(i) || a(i) > hi(i)) return {};
      continue;
    }
    double ta = (lo(i) - a(i)) / d(i), tb = (hi(i) - a(i)) / d(i);
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 >= t1) return {};
  }
  BoxChord c;
  const double len = d.norm();
  c.length = (t1 - t0) * len;
  // Through two parallel faces: the chord spans the box's whole extent along that axis (an end lying
  // on a face, as a tag standing on a slab, counts as entering through it). The thinnest such axis.
  for (int i = 0; i < 3; ++i) {
    const double extent = hi(i) - lo(i), span = std::abs(d(i)) * (t1 - t0);
    if (extent > 0.0 && span >= extent * (1.0 - 1e-9) && (c.thickness == 0.0 || extent < c.thickness)) {
      c.thickness = extent;
      c.cos_incidence = std::abs(d(i)) / len;
    }
  }
  return c;
}

double segment_box_length(const Vec3& a, const Vec3& b, const Vec3& lo, const Vec3& hi) {
  return segment_box_chord(a, b, lo, hi).length;
}

double segment_cylinder_length(const Vec3& a, const Vec3& b, const Vec2& axis, double radius, double z_min,
                               double z_max) {
  const Vec3 d = b - a;
  double t0 = 0.0, t1 = 1.0;
  // Horizontal circle: |a_xy + t d_xy − axis|² ≤ r².
  const Vec2 f(a.x() - axis.x(), a.y() - axis.y());
  const Vec2 dh(d.x(), d.y());
  const double qa = dh.squaredNorm(), qb = 2.0 * f.dot(dh), qc = f.squaredNorm() - radius * radius;
  if (qa < 1e-18) {
    if (qc > 0.0) return 0.0;
  } else {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc <= 0.0) return 0.0;
    const double s = std::sqrt(disc);
    t0 = std::max(t0, (-qb - s) / (2.0 * qa));
    t1 = std::min(t1, (-qb + s) / (2.0 * qa));
  }
  // Vertical slab.
  if (std::abs(d.z()) < 1e-15) {
    if (a.z() < z_min || a.z() > z_max) return 0.0;
  } else {
    double ta = (z_min - a.z()) / d.z(), tb = (z_max - a.z()) / d.z();
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0 ? (t1 - t0) * d.norm() : 0.0;
}

}  // namespace rtls::sim
