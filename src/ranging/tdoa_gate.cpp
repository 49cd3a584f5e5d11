#include "rtls/ranging/tdoa_gate.hpp"

#include <cmath>

namespace rtls::ranging {

std::string_view tdoa_gate_result_name(TdoaGateResult result) {
  switch (result) {
    case TdoaGateResult::kPass:
      return "pass";
    case TdoaGateResult::kExceedsBaseline:
      return "exceeds baseline";
    case TdoaGateResult::kPoorGeometry:
      return "poor geometry";
    case TdoaGateResult::kInvalid:
      return "invalid";
  }
  return "?";
}

TdoaGateResult TdoaGate::check(const AnchorSet& anchors, const TdoaMeas& m) {
  if (m.anchor_a < 0 || m.anchor_b < 0 || m.anchor_a >= anchors.size() || m.anchor_b >= anchors.size() ||
      m.anchor_a == m.anchor_b || !std::isfinite(m.ddiff)) {
    ++stats_.invalid;
    return TdoaGateResult::kInvalid;
  }
  const double baseline = (anchors.position(m.anchor_b) - anchors.position(m.anchor_a)).norm();
  const double d = std::abs(m.ddiff);
  if (!(d < baseline + options_.baseline_margin)) {
    ++stats_.exceeds_baseline;
    return TdoaGateResult::kExceedsBaseline;
  }
  if (options_.geometry_gate && !(d < options_.max_baseline_ratio * baseline)) {
    ++stats_.poor_geometry;
    return TdoaGateResult::kPoorGeometry;
  }
  ++stats_.passed;
  return TdoaGateResult::kPass;
}

}  // namespace rtls::ranging
