// Per-point evaluation (fisher_information, crlb, dop) must not touch the heap: every matrix is a
// fixed-capacity Eigen type. Checked by counting malloc calls (glibc: the executable's malloc wins and
// forwards to __libc_malloc). Skipped under AddressSanitizer, which owns malloc.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "rtls/core/constants.hpp"
#include "rtls/quality/dop.hpp"
#include "rtls/quality/measurement_set.hpp"

// GCC says __SANITIZE_ADDRESS__; clang 14 only answers __has_feature.
#if defined(__SANITIZE_ADDRESS__)
#define RTLS_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RTLS_ASAN 1
#endif
#endif
#if defined(__GLIBC__) && !defined(RTLS_ASAN)
#define RTLS_COUNT_MALLOC 1
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_mallocs{0};
}  // namespace
extern "C" void* __libc_malloc(size_t size);
extern "C" void* malloc(size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace rtls::quality {
namespace {

TEST(NoAllocation, PerPointEvaluationDoesNotAllocate) {
#ifndef RTLS_COUNT_MALLOC
  GTEST_SKIP() << "malloc cannot be counted in this build";
#else
  std::vector<Anchor> room;
  for (int k = 0; k < 8; ++k)
    room.push_back({std::to_string(k), {(k & 1) ? 10.0 : 0.0, (k & 2) ? 8.0 : 0.0, (k & 4) ? 3.0 : 0.0}, 0});
  const AnchorSet anchors(std::move(room));
  MeasurementSet hybrid = toa_set(anchors, 0.1);
  hybrid.append(tdoa_set_common_reference(anchors, 0, 0.05)).append(aoa_set(anchors, deg2rad(1.0)));
  const MeasurementSet redundant = tdoa_set_all_pairs(anchors, 0.05);  // pseudo-inverse path
  const Vec3 p(3.0, 4.0, 1.2);
  const NoiseModel noise;

  // Is the counter live? (The compiler may not elide a call whose result is used.)
  g_mallocs = 0;
  g_counting = true;
  void* probe = malloc(16);
  g_counting = false;
  free(probe);
  ASSERT_EQ(g_mallocs.load(), 1);

  double sink = 0.0;
  g_mallocs = 0;
  g_counting = true;
  for (int dims : {3, 2}) {
    sink += crlb(anchors, hybrid.view(), p, noise, dims).rms;
    sink += crlb(anchors, redundant.view(), p, noise, dims).rms;
    sink += dop(anchors, hybrid.view(), p, dims).gdop;
    sink += pseudorange_dop(anchors, hybrid.view(), p, dims).gdop;
  }
  g_counting = false;
  EXPECT_EQ(g_mallocs.load(), 0);
  EXPECT_TRUE(std::isfinite(sink));
#endif
}

}  // namespace
}  // namespace rtls::quality
