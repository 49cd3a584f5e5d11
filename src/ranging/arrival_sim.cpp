#include "rtls/ranging/arrival_sim.hpp"

#include <algorithm>
#include <random>

#include "rtls/ranging/dw1000_time.hpp"

namespace rtls::ranging {

std::vector<RawArrival> simulate_arrivals(const AnchorSet& anchors, std::span<const AnchorClock> clocks,
                                          std::span<const Vec3> tags, const ArrivalSimOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // The chip stamps a reception rx_delay after the antenna event and a transmission tx_delay before
  // it (one value per anchor for both, Anchor::antenna_delay).
  const auto stamp = [&](int i, double t, bool rx) {
    const AnchorClock& c = clocks[static_cast<size_t>(o.common_clock ? 0 : i)];
    const double d = anchors[i].antenna_delay;
    const double local =
        c.offset + (1.0 + c.drift) * (rx ? t + d : t - d) + (rx ? o.rx_noise * noise(rng) : 0.0);
    return dw_wrap(static_cast<uint64_t>(seconds_to_ticks(local)));
  };
  struct Event {
    double deliver;
    RawArrival e;
  };
  std::vector<Event> ev;
  const int n = anchors.size();
  const Vec3& ref = anchors.position(o.reference);
  for (int k = 0; o.sync_period * k < o.duration; ++k) {
    const double t = o.sync_period * k + 0.0123;
    const uint64_t tx = stamp(o.reference, t, false);
    for (int i = 0; i < n; ++i) {
      if (i == o.reference || u(rng) < o.loss) continue;
      const double ta = t + (anchors.position(i) - ref).norm() / o.speed_of_light;
      ev.push_back({ta + o.latency * u(rng),
                    {RawArrival::Kind::kSync, i, o.reference, static_cast<uint32_t>(k % 256),
                     stamp(i, ta, true), tx}});
    }
  }
  for (int k = 0; o.blink_period * k < o.duration; ++k)
    for (size_t tag = 0; tag < tags.size(); ++tag) {
      const double t = o.blink_period * k + 0.011 * static_cast<double>(tag) + 0.003;
      for (int i = 0; i < n; ++i) {
        if (u(rng) < o.loss) continue;
        const double ta = t + (tags[tag] - anchors.position(i)).norm() / o.speed_of_light;
        ev.push_back({ta + o.latency * u(rng),
                      {RawArrival::Kind::kBlink, i, static_cast<int>(tag), static_cast<uint32_t>(k % 256),
                       stamp(i, ta, true), 0}});
      }
    }
  std::stable_sort(ev.begin(), ev.end(),
                   [](const Event& a, const Event& b) { return a.deliver < b.deliver; });
  std::vector<RawArrival> out;
  out.reserve(ev.size());
  for (const auto& e : ev) out.push_back(e.e);
  return out;
}

std::vector<AnchorClock> random_clocks(int anchors, double max_drift, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> drift(-max_drift, max_drift), offset(0.0, kDwWrapSeconds);
  std::vector<AnchorClock> c;
  for (int i = 0; i < anchors; ++i) {
    const double d = drift(rng);
    c.push_back({offset(rng), d});
  }
  return c;
}

}  // namespace rtls::ranging
