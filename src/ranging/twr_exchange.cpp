#include "rtls/ranging/twr_exchange.hpp"

#include <cmath>

#include "rtls/ranging/dw1000_time.hpp"

namespace rtls::ranging {
namespace {

/// The device's 40-bit timestamp of a chip event at true time t; `step` is a time-base step (s).
uint64_t stamp(const TwrDevice& d, double t, double step, double noise) {
  const double local = (1.0 + d.clock.drift) * t + step + noise;
  return dw_wrap(d.clock.offset_ticks + static_cast<uint64_t>(seconds_to_ticks(local)));
}

}  // namespace

TwrTimestamps simulate_exchange(const ExchangeConfig& c, const TwrDevice& a, const TwrDevice& b,
                                double t_start, std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  const auto noise = [&] { return c.timestamp_noise > 0.0 ? c.timestamp_noise * unit(rng) : 0.0; };
  const auto jitter = [&] { return c.reply_jitter > 0.0 ? c.reply_jitter * unit(rng) : 0.0; };
  const double tof = c.distance / c.speed_of_light;

  TwrTimestamps ts;
  const double t0 = t_start;  // poll leaves A's antenna
  const double t1 = t0 + tof;
  const double t2 = t1 + c.reply_b + jitter();
  const double t3 = t2 + tof;
  const double step_a = c.xi_aba * (t3 - t0);
  ts.poll_tx = stamp(a, t0 - a.delays.tx, 0.0, noise());
  ts.poll_rx = stamp(b, t1 + b.delays.rx, 0.0, noise());
  ts.resp_tx = stamp(b, t2 - b.delays.tx, 0.0, noise());
  ts.resp_rx = stamp(a, t3 + a.delays.rx, step_a, noise());
  if (!uses_final_message(c.method)) return ts;
  const bool ads = c.method == TwrMethod::kAds;
  const double t4 = ads ? t3 : t3 + c.reply_a + jitter();
  const double t5 = t4 + tof;
  const double step_b = ads ? c.xi_bab * (2.0 * tof + c.t_ack) : c.xi_bab * (t5 - t2);
  ts.final_tx = stamp(a, t4 - a.delays.tx, step_a, noise());
  ts.final_rx = stamp(b, t5 + b.delays.rx, step_b, noise());
  return ts;
}

double estimate_tof(TwrMethod method, const TwrTimestamps& ts, AntennaDelays a, AntennaDelays b) {
  return time_of_flight(method, intervals_from_timestamps(ts, a, b));
}

TwrMonteCarlo run_twr_monte_carlo(const ExchangeConfig& config, double drift_a, double drift_b, int trials,
                                  uint64_t seed, AntennaDelays delays_a, AntennaDelays delays_b) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<uint64_t> offset(0, kDwMask);
  std::uniform_real_distribution<double> start(0.0, 1.0);
  const double tof = config.distance / config.speed_of_light;
  TwrMonteCarlo r;
  r.trials = trials;
  if (trials <= 0) return r;
  // Welford: numerically stable mean and variance in one pass.
  double mean = 0.0, m2 = 0.0, sq = 0.0;
  for (int i = 0; i < trials; ++i) {
    const TwrDevice a{{offset(rng), drift_a}, delays_a};
    const TwrDevice b{{offset(rng), drift_b}, delays_b};
    const TwrTimestamps ts = simulate_exchange(config, a, b, start(rng), rng);
    const double err = estimate_tof(config.method, ts, delays_a, delays_b) - tof;
    const double d = err - mean;
    mean += d / (i + 1);
    m2 += d * (err - mean);
    sq += err * err;
  }
  r.mean_tof_error = mean;
  r.std_tof_error = trials > 1 ? std::sqrt(m2 / (trials - 1)) : 0.0;
  r.mean_range_error = mean * config.speed_of_light;
  r.std_range_error = r.std_tof_error * config.speed_of_light;
  r.rmse_range = std::sqrt(sq / trials) * config.speed_of_light;
  return r;
}

}  // namespace rtls::ranging
