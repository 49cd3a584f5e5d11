// The fire-rescue site of Yang, Li, Pedrycz (2023): a 10-storey building model (floors 0.20 m apart,
// 2.00 m square) watched by one air anchor at 2.85 m and three ground anchors at 0.50 m, fibre-
// synchronised TDOA with a 25 ps TDC. The paper gives only the anchor heights; the 4 m anchor square
// is the assumption of tdoa-wls-crlb-autopositioning.md §0.1.
#pragma once

#include <vector>

#include "rtls/core/anchor.hpp"

namespace rtls::sim {

struct FireRescueSite {
  AnchorSet anchors;              ///< "1" = air anchor (TDOA reference), "2".."4" ground anchors
  std::vector<Vec3> test_points;  ///< the four points of the paper's Table 4
  double floor_spacing = 0.20;    ///< m
  double floor0_z = 0.0;          ///< m, height of floor 0 of the model
  double tag_height = 0.0;        ///< m, tag above its floor slab (the paper's test points lie on slabs)
  int floors = 10;
  double tdc_resolution = 25e-12;  ///< s
};

FireRescueSite fire_rescue_site();

/// Floor whose slab lies nearest below a tag at height z carried tag_height above it (clamped).
int floor_of(const FireRescueSite& site, double z);

}  // namespace rtls::sim
