#include "rtls/sim/clock.hpp"

#include <cmath>

namespace rtls::sim {

Clock::Clock(const ClockModel& model, uint64_t seed) : model_(model), rng_(seed) {}

double Clock::error(double t) {
  if (model_.random_walk > 0.0 && t > last_t_) {
    std::normal_distribution<double> g(0.0, model_.random_walk * std::sqrt(t - last_t_));
    walk_ += g(rng_);
  }
  if (t > last_t_) last_t_ = t;
  return model_.offset + model_.drift_ppm * 1e-6 * t + walk_;
}

double sync_residual(Clock& clock, const SyncModel& sync, double t, std::mt19937_64& rng) {
  std::normal_distribution<double> jitter(0.0, sync.jitter > 0.0 ? sync.jitter : 1.0);
  const double j = sync.jitter > 0.0 ? jitter(rng) : 0.0;
  switch (sync.kind) {
    case SyncKind::kWired:
    case SyncKind::kFibre:
      return j;
    case SyncKind::kWireless: {
      // Since the last sync the clock has run free: its deterministic drift over (t − t_s) plus the
      // jitter of the sync packet itself (the walk over one short interval is folded into the drift).
      const double interval = sync.interval > 0.0 ? sync.interval : 0.1;
      const double since = t - std::floor(t / interval) * interval;
      clock.error(t);
      return clock.drift() * since + j;
    }
    case SyncKind::kNone:
      return clock.error(t);
  }
  return 0.0;
}

}  // namespace rtls::sim
