// A lock-free latency histogram: logarithmic buckets (4 per octave, 1 µs … ~70 s), recorded by any
// thread with one relaxed atomic increment, read as percentiles and as Prometheus buckets.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

namespace rtls::serve {

class LatencyHistogram {
 public:
  static constexpr int kBuckets = 104;  ///< bucket i holds latencies up to upper(i)
  static double upper(int i);           ///< s

  void record(double seconds);
  uint64_t count() const;
  double max() const;
  /// The q-quantile (0 < q < 1), interpolated within its bucket; 0 with no samples.
  double quantile(double q) const;
  /// Prometheus histogram lines of metric `name` (seconds), cumulative, a subset of the bounds.
  void prometheus(std::string& out, const std::string& name, const std::string& help) const;

 private:
  std::array<std::atomic<uint64_t>, kBuckets + 1> buckets_{};
  std::atomic<uint64_t> max_ns_{0};
  std::atomic<uint64_t> sum_ns_{0};
};

}  // namespace rtls::serve
