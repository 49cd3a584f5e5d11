#include "rtls/calib/fire_rescue_procedure.hpp"

#include <fmt/format.h>

#include <cmath>

#include "rtls/core/constants.hpp"

namespace rtls::calib {

std::optional<std::string> check_distance(const std::string& name, double value) {
  if (!std::isfinite(value)) return fmt::format("{} = {} is not a finite number", name, value);
  if (value < 0) return fmt::format("{} = {} m is negative: a distance must be positive", name, value);
  if (value == 0) return fmt::format("{} = 0 m: the two anchors cannot stand at the same place", name);
  return std::nullopt;
}

FireRescueResult fire_rescue_procedure(const FireRescueInputs& in) {
  FireRescueResult out;
  for (const auto& [name, v] :
       {std::pair<const char*, double>{"h", in.h}, {"h0", in.h0}, {"d12", in.d12}, {"d14", in.d14}})
    if (auto e = check_distance(name, v)) out.errors.push_back(*e);
  if (in.d24)
    if (auto e = check_distance("d24", *in.d24)) out.errors.push_back(*e);
  if (!out.errors.empty()) return out;
  const double dh = in.h - in.h0;
  if (dh <= 0) {
    out.errors.push_back(fmt::format(
        "h = {} m is not above h0 = {} m: anchor 1 must be the elevated (air) anchor, or 3D TDOA has all "
        "anchors in one plane",
        in.h, in.h0));
    return out;
  }
  for (const auto& [name, d] : {std::pair<const char*, double>{"d12", in.d12}, {"d14", in.d14}})
    if (d <= dh)
      out.errors.push_back(fmt::format(
          "{} = {} m is impossible: it must be longer than the height difference h − h0 = {} m (the ground "
          "anchor would have to stand under the air anchor or closer)",
          name, d, dh));
  if (!out.errors.empty()) return out;
  out.y2 = std::sqrt(in.d12 * in.d12 - dh * dh);
  out.x4 = std::sqrt(in.d14 * in.d14 - dh * dh);
  if (in.d24) {
    const double d = *in.d24;
    if (d > in.d12 + in.d14 || d < std::abs(in.d12 - in.d14))
      out.errors.push_back(fmt::format(
          "d24 = {} m violates the triangle inequality with d12 = {} m and d14 = {} m (must lie in [{}, {}])",
          d, in.d12, in.d14, std::abs(in.d12 - in.d14), in.d12 + in.d14));
    else if (d > out.y2 + out.x4 || d < std::abs(out.y2 - out.x4))
      out.errors.push_back(
          fmt::format("d24 = {} m violates the triangle inequality with the ground distances y2 = {:.3f} m "
                      "and x4 = {:.3f} m "
                      "from the origin (must lie in [{:.3f}, {:.3f}])",
                      d, out.y2, out.x4, std::abs(out.y2 - out.x4), out.y2 + out.x4));
    if (!out.errors.empty()) return out;
    const double c = (out.x4 * out.x4 + out.y2 * out.y2 - d * d) / (2 * out.x4 * out.y2);
    out.angle_deg = rad2deg(std::acos(std::clamp(c, -1.0, 1.0)));
    const double off = *out.angle_deg - 90.0;
    // A blocked (NLOS) path only lengthens a range: too wide an angle means d24 reads long, too narrow
    // one means d12 or d14 does (d24 cannot read short). Which of d12 and d14 the ranges cannot tell.
    if (std::abs(off) > in.max_squareness_deg)
      out.errors.push_back(fmt::format(
          "the angle 2–origin–4 is {:.2f}° (from d24 = {} m), not 90°: move anchor 2 or 4 until d24 = {:.3f} "
          "m "
          "(anchor 3 would be misplaced by about {:.3f} m), or, if they stand square, {}",
          *out.angle_deg, d, std::hypot(out.x4, out.y2), std::hypot(out.x4, out.y2) * std::abs(deg2rad(off)),
          off > 0 ? fmt::format("d24 reads {:.3f} m long (a blocked path between anchors 2 and 4)",
                                d - std::hypot(out.x4, out.y2))
                  : std::string("d12 or d14 reads long (a blocked path from the air anchor): measure both "
                                "again with a clear line of sight")));
    else if (std::abs(off) > 0.5)
      out.warnings.push_back(
          fmt::format("the angle 2–origin–4 is {:.2f}° (not exactly 90°)", *out.angle_deg));
    if (!out.errors.empty()) return out;
  }
  out.anchors.add({"1", Vec3(0, 0, in.h), 0});
  out.anchors.add({"2", Vec3(0, out.y2, in.h0), 0});
  out.anchors.add({"3", Vec3(out.x4, out.y2, in.h0), 0});
  out.anchors.add({"4", Vec3(out.x4, 0, in.h0), 0});
  out.ok = true;
  return out;
}

}  // namespace rtls::calib
