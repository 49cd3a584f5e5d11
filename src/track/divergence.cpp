#include "rtls/track/divergence.hpp"

#include <cstddef>

namespace rtls::track {

void DivergenceMonitor::push(int rows, int outliers, double nis_sum) {
  ring_[static_cast<size_t>(next_)] = {rows, outliers, nis_sum};
  next_ = (next_ + 1) % kMaxWindow;
  if (filled_ < kMaxWindow) ++filled_;
}

bool DivergenceMonitor::diverged(const DivergenceOptions& o) const {
  if (!o.enabled) return false;
  const int w = o.window < 1 ? 1 : (o.window > kMaxWindow ? kMaxWindow : o.window);
  if (filled_ < w) return false;
  int rows = 0, outliers = 0;
  double nis = 0.0;
  for (int i = 1; i <= w; ++i) {
    const Entry& e = ring_[static_cast<size_t>((next_ - i + kMaxWindow) % kMaxWindow)];
    rows += e.rows;
    outliers += e.outliers;
    nis += e.nis;
  }
  if (rows == 0) return false;
  return outliers > o.outlier_fraction * rows && nis / rows > o.mean_nis;
}

void DivergenceMonitor::reset() {
  next_ = 0;
  filled_ = 0;
}

}  // namespace rtls::track
