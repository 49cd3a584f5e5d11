#include "rtls/ranging/blink_tdoa.hpp"

namespace rtls::ranging {

BlinkTdoa blink_to_tdoa(const AssembledBlink& blink, const BlinkTdoaOptions& o, std::span<TdoaMeas> out) {
  BlinkTdoa r;
  int ref = blink.find(o.reference);
  if (ref < 0) {
    if (!o.fallback_to_earliest || blink.count == 0) return r;
    r.fallback = true;
    ref = 0;
    for (int i = 1; i < blink.count; ++i)
      if (blink.times[static_cast<size_t>(i)] < blink.times[static_cast<size_t>(ref)]) ref = i;
  }
  r.reference = blink.anchors[static_cast<size_t>(ref)];
  const double t_ref = blink.times[static_cast<size_t>(ref)];
  for (int i = 0; i < blink.count && r.count < static_cast<int>(out.size()); ++i) {
    if (i == ref) continue;
    TdoaMeas& m = out[static_cast<size_t>(r.count++)];
    m = TdoaMeas{};
    m.anchor_a = r.reference;
    m.anchor_b = blink.anchors[static_cast<size_t>(i)];
    m.ddiff = o.speed_of_light * (blink.times[static_cast<size_t>(i)] - t_ref);
    m.sigma = o.sigma;
  }
  return r;
}

}  // namespace rtls::ranging
