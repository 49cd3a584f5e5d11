#include "rtls/quality/measurement_set.hpp"

#include <cmath>

#include "rtls/core/constants.hpp"

namespace rtls::quality {

MeasurementSet& MeasurementSet::append(const MeasurementSet& other) {
  for_each_kind(*this, other, [](auto& mine, const auto& theirs) {
    mine.insert(mine.end(), theirs.begin(), theirs.end());
  });
  return *this;
}

MeasurementSet toa_set(const AnchorSet& anchors, double sigma) {
  MeasurementSet set;
  for (int i = 0; i < anchors.size(); ++i) set.ranges.push_back({.anchor = i, .sigma = sigma});
  return set;
}

MeasurementSet tdoa_set_common_reference(const AnchorSet& anchors, int ref_index, double sigma_per_arrival) {
  MeasurementSet set;
  const double s = std::sqrt(2.0) * sigma_per_arrival;
  for (int i = 0; i < anchors.size(); ++i)
    if (i != ref_index) set.tdoas.push_back({.anchor_a = ref_index, .anchor_b = i, .sigma = s});
  return set;
}

MeasurementSet tdoa_set_all_pairs(const AnchorSet& anchors, double sigma_per_arrival) {
  MeasurementSet set;
  const double s = std::sqrt(2.0) * sigma_per_arrival;
  for (int a = 0; a < anchors.size(); ++a)
    for (int b = a + 1; b < anchors.size(); ++b)
      set.tdoas.push_back({.anchor_a = a, .anchor_b = b, .sigma = s});
  return set;
}

MeasurementSet aoa_set(const AnchorSet& sensors, double sigma) {
  MeasurementSet set;
  // Elevation π/2 (horizontal) keeps the placeholder angle inside the range validate() accepts.
  for (int i = 0; i < sensors.size(); ++i)
    set.aoas.push_back({.sensor = i, .elevation = kPi / 2, .sigma = sigma});
  return set;
}

}  // namespace rtls::quality
