// The models of every registered measurement kind (core/measurement.hpp lists the kinds), and the walks
// that generic code shares: every measurement with its running index (the `used` bit of a fix), every
// anchor a measurement set involves.
#pragma once

#include "rtls/models/aoa_model.hpp"
#include "rtls/models/height_model.hpp"
#include "rtls/models/range_model.hpp"
#include "rtls/models/tdoa_model.hpp"

namespace rtls::models {

/// f(measurement, index) for every measurement of a view in row order; index counts measurements
/// (ranges, then TDOAs, then AoAs …), the numbering of a fix's `used` bits.
template <class P, class F>
void for_each_measurement(const P& m, F&& f) {
  int index = 0;
  for_each_kind(m, [&](const auto& list) {
    for (const auto& x : list) f(x, index++);
  });
}

/// f(anchor index) for every anchor a measurement involves, in measurement order (repeats included).
/// With `used`, only the measurements whose bit is set (bits beyond 64 count as set).
template <class P, class F>
void for_each_anchor(const P& m, F&& f, uint64_t used = ~uint64_t{0}) {
  for_each_measurement(m, [&](const auto& x, int index) {
    if (index < 64 && ((used >> index) & 1u) == 0) return;
    for (int a : Model<std::remove_cvref_t<decltype(x)>>::anchors(x)) f(a);
  });
}

}  // namespace rtls::models
