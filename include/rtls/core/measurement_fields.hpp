// The named fields of each measurement kind, for the formats that spell them out (the JSON ingest, its
// encoder): the anchors it names and its measured values, with the member each one is stored in.
// The common fields (sigma, weight, quality) are the same for every kind and are not listed.
#pragma once

#include <array>
#include <string_view>

#include "rtls/core/measurement.hpp"

namespace rtls {

template <class K>
struct Field {
  std::string_view name;
  double K::*member;
};
template <class K>
struct AnchorField {
  std::string_view name;
  int K::*member;
};

/// kList is the array of an epoch message ("ranges"); K::kName is the "type" of a single message.
template <class K>
struct MeasurementFields;

template <>
struct MeasurementFields<RangeMeas> {
  static constexpr std::string_view kList = "ranges";
  static constexpr std::array<AnchorField<RangeMeas>, 1> kAnchors{{{"anchor", &RangeMeas::anchor}}};
  static constexpr std::array<Field<RangeMeas>, 1> kValues{{{"range", &RangeMeas::range}}};
};

template <>
struct MeasurementFields<TdoaMeas> {
  static constexpr std::string_view kList = "tdoas";
  static constexpr std::array<AnchorField<TdoaMeas>, 2> kAnchors{
      {{"a", &TdoaMeas::anchor_a}, {"b", &TdoaMeas::anchor_b}}};
  static constexpr std::array<Field<TdoaMeas>, 1> kValues{{{"ddiff", &TdoaMeas::ddiff}}};
};

template <>
struct MeasurementFields<AoaMeas> {
  static constexpr std::string_view kList = "aoas";
  static constexpr std::array<AnchorField<AoaMeas>, 1> kAnchors{{{"sensor", &AoaMeas::sensor}}};
  static constexpr std::array<Field<AoaMeas>, 2> kValues{
      {{"azimuth", &AoaMeas::azimuth}, {"elevation", &AoaMeas::elevation}}};
};

template <>
struct MeasurementFields<HeightMeas> {
  static constexpr std::string_view kList = "heights";
  static constexpr std::array<AnchorField<HeightMeas>, 0> kAnchors{};
  static constexpr std::array<Field<HeightMeas>, 1> kValues{{{"z", &HeightMeas::z}}};
};

}  // namespace rtls
