// The site a server instance runs: its name, volume, floors, zones and anchors. Floors are what a
// fire-rescue commander asks first ("which floor is FF3 on?"), so every fix is published with one.
#pragma once

#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/types.hpp"
#include "rtls/serve/zone.hpp"

namespace rtls::serve {

struct Floor {
  std::string name;
  double z = 0.0;  ///< m, height of the floor slab
};

struct Site {
  std::string name = "site";
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  ///< m, the volume shown by the web view
  std::vector<Floor> floors;                    ///< increasing z; empty = single-level site
  std::vector<Zone> zones;  ///< as configured; the running server edits its own copy (ZoneTracker)
  ZoneHysteresis zone_exit;
  AnchorSet anchors;
  /// How far below a floor slab a tag still counts as on that floor (estimates scatter in z), m.
  double floor_tolerance = 0.3;

  /// Index of the floor a tag at height z stands on: the highest slab at or below z + tolerance
  /// (0 below the lowest), -1 on a single-level site; NaN gives -1.
  int floor_of(double z) const;
  /// Name of the first zone containing p, or "".
  const std::string& zone_of(const Vec3& p) const;
};

}  // namespace rtls::serve
