#include "rtls/sim/schemes.hpp"

#include <algorithm>
#include <cmath>

#include "rtls/core/constants.hpp"
#include "rtls/models/aoa_model.hpp"
#include "rtls/ranging/twr_error.hpp"
#include "rtls/sim/noise.hpp"
#include "rtls/sim/rx_diagnostics.hpp"
#include "rtls/sim/tdoa_blinks.hpp"

namespace rtls::sim {

namespace {

constexpr double kC = kSpeedOfLightAir;

uint64_t link_key(int tag, int anchor) {
  return (static_cast<uint64_t>(tag + 1) << 32) ^ static_cast<uint64_t>(anchor);
}

// Whether a reception survives: random loss first, then the power budget.
bool received(SchemeContext& ctx, const Link& link) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (ctx.scenario.scheme.packet_loss > 0.0 && u(ctx.rng) < ctx.scenario.scheme.packet_loss) {
    ++ctx.lost_packets;
    return false;
  }
  if (rx_power_dbm(link) < ctx.scenario.scheme.sensitivity_dbm) {
    ++ctx.lost_weak;
    return false;
  }
  return true;
}

void record(SchemeContext& ctx, double t, int k, int anchor, const Link& link) {
  if (ctx.diagnostics)
    ctx.diagnostics->push_back(rx_diagnostics(t, ctx.scenario.tags[static_cast<size_t>(k)].id,
                                              ctx.scenario.anchors[static_cast<size_t>(anchor)].id, link,
                                              ctx.rng));
}

// One range over a link with every range noise term; `clock_term` in m.
double noisy_range(SchemeContext& ctx, const Link& link, double clock_term, double delay_error) {
  const RangeNoise& n = ctx.scenario.noise.range;
  std::normal_distribution<double> g(0.0, 1.0);
  const double d = link.distance;
  const double sigma = std::hypot(range_sigma(n, d), close_range_sigma(n, d));
  double tof =
      (d + link.excess + close_range_bias(n, d) + multipath_spike(n, ctx.rng) + sigma * g(ctx.rng)) / kC;
  tof += delay_error + clock_term / kC;
  tof = quantise(tof, ctx.scenario.noise.timestamp_resolution);
  return quantise(tof * kC, n.quantisation);
}

}  // namespace

double twr_clock_error(ranging::TwrMethod method, double distance, double e_tag, double e_anchor,
                       double reply_b, double reply_a) {
  ranging::TwrErrorModel model;
  model.e_a = e_tag;
  model.e_b = e_anchor;
  return ranging::tof_error_closed_form(method, distance / kC, reply_a, reply_b, model) * kC;
}

std::vector<RangeMeas> twr_round(SchemeContext& ctx, int k, const Vec3& p, double t,
                                 std::span<const Body> bodies) {
  std::vector<RangeMeas> out;
  const Scenario& s = ctx.scenario;
  Clock& tag_clock = ctx.tag_clocks[static_cast<size_t>(k)];
  tag_clock.error(t);
  for (size_t i = 0; i < s.anchors.size(); ++i) {
    const AnchorSpec& a = s.anchors[i];
    const Link link =
        ctx.propagation.link(p, a.position, t, link_key(k, static_cast<int>(i)), bodies, ctx.rng);
    if (!received(ctx, link)) continue;
    Clock& ac = ctx.anchor_clocks[i];
    ac.error(t);
    const double clock = twr_clock_error(s.scheme.variant, link.distance, tag_clock.drift(), ac.drift(),
                                         s.scheme.reply_time, s.scheme.reply_time_a);
    const double r = noisy_range(ctx, link, clock, a.antenna_delay_error);
    out.push_back({static_cast<int>(i), r, range_sigma(s.noise.range, link.distance)});
    record(ctx, t, k, static_cast<int>(i), link);
  }
  return out;
}

std::vector<TdoaMeas> tdoa_blink_at(SchemeContext& ctx, int k, const Vec3& p, double t,
                                    std::span<const Body> bodies) {
  const Scenario& s = ctx.scenario;
  const size_t n = s.anchors.size();
  std::vector<double> arrivals(n, kNaN);
  std::normal_distribution<double> jitter(0.0, 1.0);
  for (size_t i = 0; i < n; ++i) {
    const AnchorSpec& a = s.anchors[i];
    const Link link =
        ctx.propagation.link(p, a.position, t, link_key(k, static_cast<int>(i)), bodies, ctx.rng);
    if (!received(ctx, link)) continue;
    // Arrival on the common (synchronised) time base, relative to the emission.
    double ta = (link.distance + link.excess + multipath_spike(s.noise.range, ctx.rng)) / kC;
    ta += a.antenna_delay_error + sync_residual(ctx.anchor_clocks[i], s.sync, t, ctx.rng);
    ta += s.noise.arrival_jitter * jitter(ctx.rng);
    arrivals[i] = quantise(ta, s.noise.timestamp_resolution);
    record(ctx, t, k, static_cast<int>(i), link);
  }
  int ref = 0;
  while (ref < static_cast<int>(n) && !std::isfinite(arrivals[static_cast<size_t>(ref)])) ++ref;
  if (ref == static_cast<int>(n)) return {};
  TdoaBlinkOptions o;
  o.reference = ref;
  o.arrival_jitter = std::hypot(s.noise.arrival_jitter, s.sync.jitter);
  o.tdc_resolution = s.sync.tdc_resolution;
  o.speed_of_light = kC;
  return tdoas_from_arrivals(arrivals, ref, o);
}

std::vector<AoaMeas> aoa_set(SchemeContext& ctx, int k, const Vec3& p, double t,
                             std::span<const Body> bodies) {
  std::vector<AoaMeas> out;
  const Scenario& s = ctx.scenario;
  std::normal_distribution<double> g(0.0, 1.0);
  for (size_t i = 0; i < s.anchors.size(); ++i) {
    const AnchorSpec& a = s.anchors[i];
    if (!a.aoa) continue;
    const Link link =
        ctx.propagation.link(p, a.position, t, link_key(k, static_cast<int>(i)), bodies, ctx.rng);
    if (!received(ctx, link)) continue;
    const auto pred = models::predict_aoa(p, a.position);
    const double f = link.los ? 1.0 : s.noise.nlos_angle_factor;
    const double az = models::wrap_angle(pred.value(0) + f * a.azimuth_sigma * g(ctx.rng));
    const double el = std::clamp(pred.value(1) + f * a.elevation_sigma * g(ctx.rng), 0.0, kPi);
    out.push_back({static_cast<int>(i), az, el, 0.5 * (a.azimuth_sigma + a.elevation_sigma)});
    record(ctx, t, k, static_cast<int>(i), link);
  }
  return out;
}

std::vector<InterAnchorRange> inter_anchor_ranges(SchemeContext& ctx, int rounds,
                                                  std::vector<RxDiagnostics>* diagnostics,
                                                  std::mt19937_64* diag_rng) {
  std::vector<InterAnchorRange> out;
  const Scenario& s = ctx.scenario;
  const size_t n = s.anchors.size();
  for (int r = 0; r < rounds; ++r) {
    const double t = r / s.scheme.rate;
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j) {
        const AnchorSpec &a = s.anchors[i], &b = s.anchors[j];
        const uint64_t key = (0xA11ULL << 40) ^ (i << 20) ^ j;
        const Link link = ctx.propagation.link(a.position, b.position, t, key, {}, ctx.rng);
        if (!received(ctx, link)) continue;
        const double clock =
            twr_clock_error(ranging::TwrMethod::kAltDs, link.distance, ctx.anchor_clocks[i].drift(),
                            ctx.anchor_clocks[j].drift(), s.scheme.reply_time, s.scheme.reply_time_a);
        const double range =
            noisy_range(ctx, link, clock, 0.5 * (a.antenna_delay_error + b.antenna_delay_error));
        out.push_back({a.id, b.id, range, range_sigma(s.noise.range, link.distance), t});
        if (diagnostics != nullptr && diag_rng != nullptr)
          diagnostics->push_back(rx_diagnostics(t, a.id, b.id, link, *diag_rng));
      }
  }
  return out;
}

}  // namespace rtls::sim
