// The radio link between a tag and an anchor at one instant: true distance, the obstacles the direct
// path crosses (site boxes at their position at t, and the bodies of people carrying tags), the NLOS
// excess path length and the direct-path attenuation they cause (materials.hpp, noise.hpp).
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "rtls/sim/scenario.hpp"

namespace rtls::sim {

/// A person's body: a vertical cylinder.
struct Body {
  Vec2 axis = Vec2::Zero();
  double radius = 0.2;
  double z_min = 0.0, z_max = 1.8;
  int tag = -1;  ///< index of the tag the person carries
};

struct Link {
  double distance = 0.0;        ///< m, |tag − anchor|
  double excess = 0.0;          ///< m, NLOS excess of the first path (≥ 0)
  double attenuation_db = 0.0;  ///< dB, direct-path loss through obstacles
  bool los = true;              ///< nothing on the direct path
};

class Propagation {
 public:
  Propagation(const Scenario& scenario, uint64_t seed) : scenario_(scenario), seed_(seed) {}

  /// Obstacles on the segment a→b at t.
  std::vector<Crossing> crossings(const Vec3& a, const Vec3& b, double t, std::span<const Body> bodies) const;
  /// link_key identifies the (tag, anchor) pair; with the 0.5 m cell of the tag it keys the persistent
  /// part of the NLOS excess.
  Link link(const Vec3& tag, const Vec3& anchor, double t, uint64_t link_key, std::span<const Body> bodies,
            std::mt19937_64& rng) const;

  /// The body of a person carrying tag k at `tag_position` heading along `heading`.
  Body body(int k, const Vec3& tag_position, const Vec2& heading) const;

 private:
  const Scenario& scenario_;
  uint64_t seed_;
};

}  // namespace rtls::sim
