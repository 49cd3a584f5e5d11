// Divergence detection over a sliding window of epochs: the share of rows whose normalised
// innovation |e| exceeds the gate threshold and (both must hold) the mean NIS of the window (each row's e²
// clamped at `nis_clamp` so that one wild outlier cannot declare a divergence alone). A consistent filter has
// a mean NIS near 1 and few outliers; a lost one has most rows far out, whether the gate rejected them
// or (while open) let them in.
#pragma once

#include <array>

namespace rtls::track {

struct DivergenceOptions {
  bool enabled = true;
  int window = 20;                ///< epochs (at most kMaxWindow)
  double outlier_fraction = 0.6;  ///< share of rows with |e| > threshold that declares divergence
  double mean_nis = 9.0;          ///< and a window mean NIS above this
  double nis_clamp = 100.0;
};

class DivergenceMonitor {
 public:
  static constexpr int kMaxWindow = 64;
  /// Adds one epoch: rows judged, rows with |e| > threshold, sum of clamped e².
  void push(int rows, int outliers, double nis_sum);
  /// True when a full window says the filter is lost.
  bool diverged(const DivergenceOptions& o) const;
  void reset();

 private:
  struct Entry {
    int rows = 0, outliers = 0;
    double nis = 0.0;
  };
  std::array<Entry, kMaxWindow> ring_{};
  int next_ = 0, filled_ = 0;
};

}  // namespace rtls::track
