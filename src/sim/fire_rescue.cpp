#include "rtls/sim/fire_rescue.hpp"

#include <algorithm>
#include <cmath>

namespace rtls::sim {

FireRescueSite fire_rescue_site() {
  FireRescueSite s;
  s.anchors = AnchorSet(
      {{"1", {0, 0, 2.85}, 0}, {"2", {0, 4, 0.50}, 0}, {"3", {4, 4, 0.50}, 0}, {"4", {4, 0, 0.50}, 0}});
  s.test_points = {{1.50, 1.40, 0.80}, {2.60, 2.80, 1.20}, {1.90, 2.10, 1.60}, {1.30, 1.70, 1.80}};
  return s;
}

int floor_of(const FireRescueSite& site, double z) {
  const int f = static_cast<int>(std::lround((z - site.floor0_z - site.tag_height) / site.floor_spacing));
  return std::clamp(f, 0, site.floors - 1);
}

}  // namespace rtls::sim
