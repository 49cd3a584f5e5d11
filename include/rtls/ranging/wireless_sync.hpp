// Wireless clock synchronisation of TDOA anchors from a reference anchor's sync packets (the ATLAS
// ClockModel, peers-and-datasets.md §1.2), one small Kalman filter per anchor.
//
// The reference anchor's clock is the timebase τ. Anchor i's clock reads L = τ + θ(τ), with offset θ
// and drift δ = dθ/dτ (δ ≈ e_i − e_ref, a fraction). A sync packet sent at reference time τ_tx reaches
// anchor i at τ = τ_tx + |R − A_i|/c, so each packet observes z = L_rx − τ = θ(τ) + noise.
//
// State x = [θ, δ] (named indices below), constant-drift model with white frequency noise q_θ (s²/s)
// and random-walk frequency noise q_δ (1/s):
//   F = [[1, Δ], [0, 1]],   Q = [[q_θΔ + q_δΔ³/3, q_δΔ²/2], [q_δΔ²/2, q_δΔ]],   H = [1, 0],   R = σ_z².
// A reception at local time L converts to τ = (L − θ_k + δ_k·τ_k)/(1 + δ_k), the solution of
// L = τ + θ_k + δ_k(τ − τ_k).
//
// Health per anchor: updates, age (time since the last accepted sync), the last innovation and an RMS
// of recent innovations, 1σ of θ. An anchor is usable only when it has ≥ 2 accepted syncs and its
// last one is at most max_age old; arrivals from anything else are rejected (counted). A sync whose
// innovation exceeds gate·√S is rejected as an outlier; `max_consecutive_rejects` in a row mean the
// clock jumped, and the filter restarts. No allocation after construction.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace rtls::ranging {

enum ClockState : int { kClockOffset = 0, kClockDrift = 1, kClockStateDim = 2 };

struct WirelessSyncOptions {
  double measurement_sigma =
      100e-12;                  ///< s, 1σ of z (RX timestamp noise at the anchor; the TX stamp is exact)
  double offset_noise = 1e-21;  ///< q_θ, s²/s (white frequency noise)
  double drift_noise = 1e-20;   ///< q_δ, 1/s (random walk of the frequency offset)
  double initial_drift_sigma = 40e-6;  ///< 1σ of δ before the second sync (±20 ppm on each side)
  double max_age = 0.4;                ///< s; older sync makes an anchor stale (ATLAS SYNC_TIMEOUT)
  double gate = 6.0;                   ///< innovation gate, in σ of the innovation
  int max_consecutive_rejects = 3;
};

struct SyncHealth {
  bool usable = false;
  int updates = 0;   ///< accepted syncs since the last (re)start
  int rejected = 0;  ///< syncs rejected by the gate (total)
  int restarts = 0;
  double age = 0.0;            ///< s since the last accepted sync (at the time asked)
  double last_residual = 0.0;  ///< s, innovation of the last accepted sync
  double residual_rms = 0.0;   ///< s, exponentially weighted RMS of recent innovations (weight 1/16)
  double offset = 0.0;         ///< s, θ
  double drift = 0.0;          ///< fraction, δ
  double offset_sigma = 0.0;   ///< s, 1σ of θ
};

struct WirelessSyncStats {
  uint64_t syncs = 0;
  uint64_t syncs_rejected = 0;
  uint64_t arrivals_converted = 0;
  uint64_t arrivals_stale = 0;  ///< arrivals rejected because the anchor's sync is stale or not yet valid
};

class WirelessSync {
 public:
  /// `sync_tof[i]`: s of flight from the reference antenna to anchor i (|R − A_i|/c); the reference's
  /// own entry is ignored.
  WirelessSync(int reference, std::vector<double> sync_tof, const WirelessSyncOptions& options = {});

  /// One sync packet received by `anchor` at its local time `local_rx` (s), sent at reference time
  /// `ref_tx` (s). Returns whether it was accepted.
  bool on_sync(int anchor, double local_rx, double ref_tx);

  /// Reference-time of a reception at `anchor`'s local time (s); nullopt (counted) if the anchor's
  /// sync is stale or not yet valid. The reference's own receptions pass unchanged.
  std::optional<double> to_reference(int anchor, double local);

  SyncHealth health(int anchor, double at_reference_time) const;
  int reference() const { return reference_; }
  int size() const { return static_cast<int>(clocks_.size()); }
  const WirelessSyncStats& stats() const { return stats_; }

 private:
  using Vec2 = Eigen::Vector2d;
  using Mat2 = Eigen::Matrix2d;
  struct Clock {
    Vec2 x = Vec2::Zero();
    Mat2 p = Mat2::Zero();
    double t = 0.0;  ///< reference time of the state
    int updates = 0;
    int consecutive_rejects = 0;
    int rejected = 0;
    int restarts = 0;
    double last_residual = 0.0;
    double residual_ms = 0.0;
  };
  void start(Clock& c, double z, double tau) const;

  int reference_;
  std::vector<double> tof_;
  WirelessSyncOptions options_;
  std::vector<Clock> clocks_;
  WirelessSyncStats stats_;
};

}  // namespace rtls::ranging
