#include "rtls/ranging/wireless_sync.hpp"

#include <cmath>
#include <utility>

namespace rtls::ranging {

WirelessSync::WirelessSync(int reference, std::vector<double> sync_tof, const WirelessSyncOptions& options)
    : reference_(reference), tof_(std::move(sync_tof)), options_(options), clocks_(tof_.size()) {}

void WirelessSync::start(Clock& c, double z, double tau) const {
  c.x = Vec2(z, 0.0);
  c.p = Mat2::Zero();
  c.p(kClockOffset, kClockOffset) = options_.measurement_sigma * options_.measurement_sigma;
  c.p(kClockDrift, kClockDrift) = options_.initial_drift_sigma * options_.initial_drift_sigma;
  c.t = tau;
  c.updates = 1;
  c.consecutive_rejects = 0;
  c.last_residual = 0.0;
  c.residual_ms = 0.0;
}

bool WirelessSync::on_sync(int anchor, double local_rx, double ref_tx) {
  if (anchor < 0 || anchor >= size() || anchor == reference_ || !std::isfinite(local_rx) ||
      !std::isfinite(ref_tx))
    return false;
  ++stats_.syncs;
  Clock& c = clocks_[static_cast<size_t>(anchor)];
  const double tau = ref_tx + tof_[static_cast<size_t>(anchor)];
  const double z = local_rx - tau;
  if (c.updates == 0) {
    start(c, z, tau);
    return true;
  }
  // Predict to the packet's reference time (a late, out-of-order packet predicts backwards; the
  // process noise uses |Δ|).
  const double dt = tau - c.t;
  const double adt = std::abs(dt);
  Mat2 f = Mat2::Identity();
  f(kClockOffset, kClockDrift) = dt;
  Mat2 q;
  const double qo = options_.offset_noise, qd = options_.drift_noise;
  q << qo * adt + qd * adt * adt * adt / 3.0, qd * dt * adt / 2.0, qd * dt * adt / 2.0, qd * adt;
  const Vec2 x_pred = f * c.x;
  const Mat2 p_pred = f * c.p * f.transpose() + q;
  const double r = options_.measurement_sigma * options_.measurement_sigma;
  const double s = p_pred(kClockOffset, kClockOffset) + r;
  const double innovation = z - x_pred(kClockOffset);
  if (c.updates >= 2 && std::abs(innovation) > options_.gate * std::sqrt(s)) {
    ++c.rejected;
    ++stats_.syncs_rejected;
    if (++c.consecutive_rejects >= options_.max_consecutive_rejects) {  // the clock jumped: start over
      ++c.restarts;
      const int rejected = c.rejected, restarts = c.restarts;
      start(c, z, tau);
      c.rejected = rejected;
      c.restarts = restarts;
    }
    return false;
  }
  const Vec2 k = p_pred.col(kClockOffset) / s;
  c.x = x_pred + k * innovation;
  // Joseph form keeps P symmetric and positive under rounding (P spans 1e-20 s² to 1e-9).
  Mat2 ikh = Mat2::Identity();
  ikh.col(kClockOffset) -= k;
  c.p = ikh * p_pred * ikh.transpose() + r * k * k.transpose();
  c.t = tau;
  ++c.updates;
  c.consecutive_rejects = 0;
  c.last_residual = innovation;
  c.residual_ms += (innovation * innovation - c.residual_ms) / 16.0;
  return true;
}

std::optional<double> WirelessSync::to_reference(int anchor, double local) {
  if (anchor == reference_) {
    ++stats_.arrivals_converted;
    return local;
  }
  if (anchor < 0 || anchor >= size()) {
    ++stats_.arrivals_stale;
    return std::nullopt;
  }
  const Clock& c = clocks_[static_cast<size_t>(anchor)];
  if (c.updates < 2) {
    ++stats_.arrivals_stale;
    return std::nullopt;
  }
  const double theta = c.x(kClockOffset), delta = c.x(kClockDrift);
  const double tau = (local - theta + delta * c.t) / (1.0 + delta);
  if (std::abs(tau - c.t) > options_.max_age) {
    ++stats_.arrivals_stale;
    return std::nullopt;
  }
  ++stats_.arrivals_converted;
  return tau;
}

SyncHealth WirelessSync::health(int anchor, double at) const {
  SyncHealth h;
  if (anchor == reference_) {
    h.usable = true;
    return h;
  }
  if (anchor < 0 || anchor >= size()) return h;
  const Clock& c = clocks_[static_cast<size_t>(anchor)];
  h.updates = c.updates;
  h.rejected = c.rejected;
  h.restarts = c.restarts;
  h.age = at - c.t;
  h.last_residual = c.last_residual;
  h.residual_rms = std::sqrt(c.residual_ms);
  h.offset = c.x(kClockOffset);
  h.drift = c.x(kClockDrift);
  h.offset_sigma = std::sqrt(c.p(kClockOffset, kClockOffset));
  h.usable = c.updates >= 2 && std::abs(h.age) <= options_.max_age;
  return h;
}

}  // namespace rtls::ranging
