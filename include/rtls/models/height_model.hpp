// Height measurement model: a direct observation of the tag's z in the site frame — a barometric
// altitude referred to the site (a reference barometer at a known height takes out the weather), or a
// known mounting height (a forklift tag, a tag on a helmet at a known floor).
//   h(p) = p_z,   ∂h/∂p = (0, 0, 1); it involves no anchor.
// Unlike SolveOptions::fixed_height (the z unknown removed, exactly known), a height measurement is one
// more row with its own σ, so the solvers, trackers and the CRLB weigh it against the radio rows.
#pragma once

#include "rtls/core/measurement.hpp"
#include "rtls/models/measurement_model.hpp"

namespace rtls::models {

template <>
struct Model<HeightMeas> {
  static constexpr std::array<bool, 1> kAngle{false};
  static constexpr int kRows = 1, kAnchors = 0;
  static constexpr const char* kUnknownAnchor = "height refers to an unknown anchor";  // (it names none)
  static std::array<int, 0> anchors(const HeightMeas&) { return {}; }
  static VecN<1> value(const HeightMeas& m) { return VecN<1>(m.z); }
  static Prediction<1, 0> predict(const HeightMeas&, const std::array<Vec3, 0>&, const Vec3& p) {
    Prediction<1, 0> out;
    out.value(0) = p.z();
    out.tag << 0.0, 0.0, 1.0;
    out.valid = true;
    return out;
  }
  static double default_sigma(const NoiseModel& n) { return n.height_sigma; }
  static const char* check(const HeightMeas& m) {
    return std::isfinite(m.z) ? nullptr : "height is not finite";
  }
  static bool possible(const HeightMeas&, const std::array<Vec3, 0>&) { return true; }
  static VecN<1> range_bias(int) { return VecN<1>::Zero(); }
};

}  // namespace rtls::models
