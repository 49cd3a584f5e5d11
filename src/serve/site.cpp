#include "rtls/serve/site.hpp"

#include <cmath>

namespace rtls::serve {

int Site::floor_of(double z) const {
  if (floors.empty() || !std::isfinite(z)) return -1;
  int f = 0;
  for (size_t i = 0; i < floors.size(); ++i)
    if (floors[i].z <= z + floor_tolerance) f = static_cast<int>(i);
  return f;
}

const std::string& Site::zone_of(const Vec3& p) const {
  static const std::string none;
  for (const auto& z : zones)
    if (z.contains(p)) return z.name;
  return none;
}

}  // namespace rtls::serve
