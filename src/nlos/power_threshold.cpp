#include "rtls/nlos/power_threshold.hpp"

namespace rtls::nlos {

ChannelClass classify_binary(const PowerThreshold& t, double power_diff) {
  return power_diff < t.los_below ? ChannelClass::kLos : ChannelClass::kNlos;
}

ChannelClass classify_three(const PowerThreshold& t, double power_diff) {
  if (power_diff < t.los_below) return ChannelClass::kLos;
  if (power_diff > t.nlos_above || power_diff != power_diff) return ChannelClass::kNlos;
  return ChannelClass::kMp;
}

}  // namespace rtls::nlos
