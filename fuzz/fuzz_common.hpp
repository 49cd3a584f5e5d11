// What both libFuzzer targets share: the site the inputs are decoded against and an exact comparison
// of two epochs (the round-trip invariant the targets check on every accepted message).
#pragma once

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "rtls/serve/wire.hpp"

namespace rtls::fuzz {

inline const AnchorSet& site() {
  static const AnchorSet s({{"A1", Vec3(0, 0, 2)},
                            {"A2", Vec3(10, 0, 2)},
                            {"A3", Vec3(10, 8, 2)},
                            {"7", Vec3(0, 8, 3)},
                            {"S1", Vec3(5, 4, 3)}});
  return s;
}

inline bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

/// Aborts (a libFuzzer crash) unless the two epochs hold exactly the same values.
inline void require_same(const Epoch& a, const Epoch& b) {
  bool ok = same(a.t, b.t) && a.tag == b.tag && a.ranges.size() == b.ranges.size() &&
            a.tdoas.size() == b.tdoas.size() && a.aoas.size() == b.aoas.size();
  for (size_t i = 0; ok && i < a.ranges.size(); ++i) {
    const auto &x = a.ranges[i], &y = b.ranges[i];
    ok = x.anchor == y.anchor && same(x.range, y.range) && same(x.sigma, y.sigma) &&
         same(x.weight, y.weight) && same(x.quality, y.quality);
  }
  for (size_t i = 0; ok && i < a.tdoas.size(); ++i) {
    const auto &x = a.tdoas[i], &y = b.tdoas[i];
    ok = x.anchor_a == y.anchor_a && x.anchor_b == y.anchor_b && same(x.ddiff, y.ddiff) &&
         same(x.sigma, y.sigma) && same(x.weight, y.weight) && same(x.quality, y.quality);
  }
  for (size_t i = 0; ok && i < a.aoas.size(); ++i) {
    const auto &x = a.aoas[i], &y = b.aoas[i];
    ok = x.sensor == y.sensor && same(x.azimuth, y.azimuth) && same(x.elevation, y.elevation) &&
         same(x.sigma, y.sigma) && same(x.weight, y.weight) && same(x.quality, y.quality);
  }
  ok = ok && a.diagnostics.size() == b.diagnostics.size();
  for (size_t i = 0; ok && i < a.diagnostics.size(); ++i) {
    ok = a.diagnostics[i].anchor == b.diagnostics[i].anchor;
    for (const auto& f : kLinkDiagnosticsFieldTable)
      ok = ok && same(a.diagnostics[i].*f.member, b.diagnostics[i].*f.member);
  }
  if (!ok) std::abort();
}

}  // namespace rtls::fuzz
