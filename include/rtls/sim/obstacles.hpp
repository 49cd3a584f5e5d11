// Obstacles of a site: axis-aligned boxes (walls, floor slabs, columns, blocks; optionally moving) and
// the vertical cylinder that stands for a person's body. The NLOS model asks how much of the direct
// path between a tag and an anchor lies inside each of them (ray–box intersection, slab method).
#pragma once

#include <string>
#include <vector>

#include "rtls/core/types.hpp"

namespace rtls::sim {

struct Box {
  std::string name;
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  int material = -1;                     ///< index into the scenario's material table
  Vec3 motion_amplitude = Vec3::Zero();  ///< m; a moving obstacle oscillates sinusoidally about its place
  double motion_period = 0.0;            ///< s; 0 = stationary
};

/// The box at time t (moved by amplitude·sin(2πt/period)).
Box box_at(const Box& box, double t);

/// The part of a segment inside a box. When the segment passes through the two faces normal to one
/// axis (enters through one, leaves through the opposite one, as a ray through a pane or a floor slab),
/// `thickness` is the box's extent along that axis and `cos_incidence` the cosine between the segment
/// and that axis; otherwise (a corner clipped, an end inside the box) both are 0.
struct BoxChord {
  double length = 0.0;
  double thickness = 0.0;
  double cos_incidence = 0.0;
};
BoxChord segment_box_chord(const Vec3& a, const Vec3& b, const Vec3& box_min, const Vec3& box_max);

/// Length of the segment a→b inside the box (0 if it misses; the whole length if both ends are inside).
double segment_box_length(const Vec3& a, const Vec3& b, const Vec3& box_min, const Vec3& box_max);

/// Length of the segment a→b inside the vertical cylinder of the given axis (x, y), radius and z range.
double segment_cylinder_length(const Vec3& a, const Vec3& b, const Vec2& axis, double radius, double z_min,
                               double z_max);

/// One obstacle the direct path crosses.
struct Crossing {
  int obstacle = -1;  ///< index of the box, or −1 − k for the body of tag k
  int material = -1;
  double length = 0.0;         ///< m of the direct path inside it
  double thickness = 0.0;      ///< m, of a box crossed through two parallel faces (else 0)
  double cos_incidence = 0.0;  ///< against the normal of those faces (else 0)
};

}  // namespace rtls::sim
