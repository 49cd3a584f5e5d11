// Clocks of anchors and tags and how the anchors are synchronised (docs/simulation.md §Clocks):
//   error(t) = offset + drift_ppm·1e-6·t + W(t),  W a Wiener process with W(0) = 0 and
//              Var W(t) = random_walk²·t  (random_walk in s/√s)
// Synchronisation leaves a residual time error per anchor at each reception:
//   wired / fibre: N(0, jitter²)  (the distributed clock removes offset and drift; the TDC quantises the
//                  differences, see schemes.hpp)
//   wireless:      drift·(t − t_s) + N(0, jitter²), t_s = the last sync packet (every `interval` s)
//   none:          error(t)
#pragma once

#include <cstdint>
#include <random>

namespace rtls::sim {

struct ClockModel {
  double offset = 0.0;       ///< s
  double drift_ppm = 0.0;    ///< frequency error, ppm
  double random_walk = 0.0;  ///< s/√s
};

enum class SyncKind { kWired, kFibre, kWireless, kNone };

struct SyncModel {
  SyncKind kind = SyncKind::kFibre;
  double tdc_resolution = 0.0;  ///< s, quantisation step of a time difference (0 = none)
  double jitter = 0.0;          ///< s, 1σ of the residual per reception (wired/fibre) or per sync (wireless)
  double interval = 0.1;        ///< s, wireless sync period
};

/// One clock. error(t) must be called with non-decreasing t (the random walk is integrated forward).
class Clock {
 public:
  Clock(const ClockModel& model, uint64_t seed);
  double error(double t);
  double drift() const { return model_.drift_ppm * 1e-6; }

 private:
  ClockModel model_;
  std::mt19937_64 rng_;
  double last_t_ = 0.0;
  double walk_ = 0.0;
};

/// Residual time error (s) of an anchor's time stamp at t after synchronisation; the jitter comes
/// from rng. `clock` is the anchor's clock (advanced to t).
double sync_residual(Clock& clock, const SyncModel& sync, double t, std::mt19937_64& rng);

}  // namespace rtls::sim
