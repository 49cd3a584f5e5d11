#include "rtls/serve/latency.hpp"

#include <fmt/format.h>

#include <cmath>

namespace rtls::serve {

double LatencyHistogram::upper(int i) { return 1e-6 * std::exp2(i / 4.0); }

void LatencyHistogram::record(double seconds) {
  if (!(seconds >= 0.0)) seconds = 0.0;
  int i = 0;
  if (seconds > 1e-6) i = static_cast<int>(std::ceil(4.0 * std::log2(seconds / 1e-6)));
  if (i > kBuckets) i = kBuckets;  // the overflow bucket
  buckets_[static_cast<size_t>(i)].fetch_add(1, std::memory_order_relaxed);
  const auto ns = static_cast<uint64_t>(seconds * 1e9);
  sum_ns_.fetch_add(ns, std::memory_order_relaxed);
  uint64_t m = max_ns_.load(std::memory_order_relaxed);
  while (ns > m && !max_ns_.compare_exchange_weak(m, ns, std::memory_order_relaxed)) {
  }
}

uint64_t LatencyHistogram::count() const {
  uint64_t n = 0;
  for (const auto& b : buckets_) n += b.load(std::memory_order_relaxed);
  return n;
}

double LatencyHistogram::max() const {
  return static_cast<double>(max_ns_.load(std::memory_order_relaxed)) * 1e-9;
}

double LatencyHistogram::quantile(double q) const {
  std::array<uint64_t, kBuckets + 1> b{};
  uint64_t n = 0;
  for (size_t i = 0; i < b.size(); ++i) n += b[i] = buckets_[i].load(std::memory_order_relaxed);
  if (n == 0) return 0.0;
  const double target = q * static_cast<double>(n);
  double seen = 0.0;
  for (int i = 0; i <= kBuckets; ++i) {
    const double c = static_cast<double>(b[static_cast<size_t>(i)]);
    if (seen + c >= target && c > 0) {
      const double lo = i == 0 ? 0.0 : upper(i - 1);
      const double hi = i == kBuckets ? max() : upper(i);
      return lo + (hi - lo) * (target - seen) / c;
    }
    seen += c;
  }
  return max();
}

void LatencyHistogram::prometheus(std::string& out, const std::string& name, const std::string& help) const {
  out += fmt::format("# HELP {} {}\n# TYPE {} histogram\n", name, help, name);
  uint64_t cum = 0;
  for (int i = 0; i < kBuckets; ++i) {
    cum += buckets_[static_cast<size_t>(i)].load(std::memory_order_relaxed);
    if (i % 4 == 0 && i <= 80) out += fmt::format("{}_bucket{{le=\"{:.6g}\"}} {}\n", name, upper(i), cum);
  }
  cum += buckets_[kBuckets].load(std::memory_order_relaxed);
  out += fmt::format("{}_bucket{{le=\"+Inf\"}} {}\n", name, cum);
  out += fmt::format("{}_sum {:.9f}\n{}_count {}\n", name,
                     static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) * 1e-9, name, cum);
}

}  // namespace rtls::serve
