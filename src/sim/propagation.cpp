#include "rtls/sim/propagation.hpp"

#include <algorithm>
#include <cmath>

#include "rtls/sim/noise.hpp"

namespace rtls::sim {

std::vector<Crossing> Propagation::crossings(const Vec3& a, const Vec3& b, double t,
                                             std::span<const Body> bodies) const {
  std::vector<Crossing> out;
  const auto& obstacles = scenario_.site.obstacles;
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const Box box = box_at(obstacles[i], t);
    const BoxChord c = segment_box_chord(a, b, box.min, box.max);
    if (c.length > 0.0)
      out.push_back({static_cast<int>(i), box.material, c.length, c.thickness, c.cos_incidence});
  }
  if (!bodies.empty()) {
    int mat = -1;
    for (size_t m = 0; m < scenario_.materials.size(); ++m)
      if (scenario_.materials[m].name == "human") mat = static_cast<int>(m);
    if (mat >= 0)
      for (const Body& body : bodies) {
        const double len = segment_cylinder_length(a, b, body.axis, body.radius, body.z_min, body.z_max);
        if (len > 0.0) out.push_back({-1 - body.tag, mat, len});
      }
  }
  return out;
}

Link Propagation::link(const Vec3& tag, const Vec3& anchor, double t, uint64_t link_key,
                       std::span<const Body> bodies, std::mt19937_64& rng) const {
  Link l;
  l.distance = (tag - anchor).norm();
  const auto cr = crossings(tag, anchor, t, bodies);
  l.los = cr.empty();
  if (!l.los) {
    // The persistent excess belongs to the link and to the 0.5 m cell the tag is in: constant for a
    // static geometry, new draws along a path (each blocking episode of a runner differs).
    uint64_t cell = link_key;
    for (int i = 0; i < 3; ++i)
      cell = cell * 0x100000001B3ULL ^ static_cast<uint64_t>(static_cast<int64_t>(std::floor(tag(i) / 0.5)));
    l.excess = nlos_excess(cr, scenario_.materials, seed_, cell, rng);
    l.attenuation_db = nlos_attenuation(cr, scenario_.materials);
  }
  return l;
}

Body Propagation::body(int k, const Vec3& tag_position, const Vec2& heading) const {
  const CarrierSpec& c = scenario_.tags[static_cast<size_t>(k)].carrier;
  Body b;
  b.axis = body_axis(tag_position, heading, c);
  b.radius = c.radius;
  b.tag = k;
  // The person stands on the highest floor below the tag (or at z = 0 on a single-level site).
  double floor = 0.0;
  for (double f : scenario_.site.floors)
    if (f <= tag_position.z()) floor = f;
  b.z_min = floor;
  b.z_max = floor + c.height;
  return b;
}

}  // namespace rtls::sim
