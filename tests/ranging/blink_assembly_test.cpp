// Blink assembly: complete, duplicate, missing, out-of-order, late and overflowing arrivals.
#include "rtls/ranging/blink_assembly.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <vector>

namespace rtls::ranging {
namespace {

struct Collected {
  std::vector<AssembledBlink> blinks;
  void operator()(const AssembledBlink& b) { blinks.push_back(b); }
};

BlinkAssemblyOptions options(double window = 1e-3, int min_anchors = 3) {
  BlinkAssemblyOptions o;
  o.window = window;
  o.min_anchors = min_anchors;
  return o;
}

TEST(BlinkAssembly, ABlinkIsEmittedOnceItsWindowHasPassed) {
  BlinkAssembler a(options());
  Collected out;
  a.add({0, 7, 0, 1.0000001}, out);
  a.add({0, 7, 2, 1.0000000}, out);  // earlier than the first report: fine
  a.add({0, 7, 1, 1.0000003}, out);
  EXPECT_TRUE(out.blinks.empty());
  a.advance(1.0009, out);
  EXPECT_TRUE(out.blinks.empty());
  a.advance(1.0011, out);
  ASSERT_EQ(out.blinks.size(), 1u);
  const AssembledBlink& b = out.blinks[0];
  EXPECT_EQ(b.tag, 0);
  EXPECT_EQ(b.seq, 7u);
  EXPECT_EQ(b.count, 3);
  EXPECT_DOUBLE_EQ(b.t_first, 1.0);
  EXPECT_EQ(b.find(2), 1);
  EXPECT_DOUBLE_EQ(b.times[1], 1.0);
  EXPECT_EQ(a.open_blinks(), 0);
  EXPECT_EQ(a.stats().emitted, 1u);
}

TEST(BlinkAssembly, DuplicatesAreCountedAndTheFirstReportKept) {
  BlinkAssembler a(options());
  Collected out;
  a.add({0, 1, 0, 2.0}, out);
  a.add({0, 1, 1, 2.0000001}, out);
  a.add({0, 1, 1, 2.0000009}, out);
  a.add({0, 1, 2, 2.0000002}, out);
  a.flush(out);
  ASSERT_EQ(out.blinks.size(), 1u);
  EXPECT_EQ(out.blinks[0].count, 3);
  EXPECT_DOUBLE_EQ(out.blinks[0].times[static_cast<size_t>(out.blinks[0].find(1))], 2.0000001);
  EXPECT_EQ(a.stats().duplicates, 1u);
}

TEST(BlinkAssembly, BlinksWithTooFewAnchorsAreCountedNotEmitted) {
  BlinkAssembler a(options());
  Collected out;
  a.add({0, 1, 0, 1.0}, out);
  a.add({0, 1, 1, 1.0}, out);  // anchor 2 missed the blink
  a.add({0, 2, 0, 1.1}, out);  // closes blink 1
  a.add({0, 2, 1, 1.1}, out);
  a.add({0, 2, 2, 1.1}, out);
  a.flush(out);
  ASSERT_EQ(out.blinks.size(), 1u);
  EXPECT_EQ(out.blinks[0].seq, 2u);
  EXPECT_EQ(a.stats().too_few_anchors, 1u);
}

TEST(BlinkAssembly, LateAndOutsideWindowArrivalsAreRejected) {
  BlinkAssembler a(options());
  Collected out;
  for (int i = 0; i < 3; ++i) a.add({0, 1, i, 1.0}, out);
  a.add({0, 2, 0, 1.1}, out);  // closes seq 1
  ASSERT_EQ(out.blinks.size(), 1u);
  a.add({0, 1, 3, 1.0000004}, out);  // belongs to the closed blink
  EXPECT_EQ(a.stats().late, 1u);
  a.add({0, 2, 1, 1.1005}, out);  // within the window of seq 2
  a.add({0, 2, 2, 1.1015}, out);  // same key, 1.5 ms after its first arrival
  EXPECT_EQ(a.stats().outside_window, 1u);
  a.add({1, 9, 0, 0.5}, out);  // far older than anything open
  EXPECT_EQ(a.stats().late, 2u);
  a.flush(out);
  EXPECT_EQ(out.blinks.size(), 1u);  // seq 2 has two arrivals only
  EXPECT_EQ(a.stats().too_few_anchors, 1u);
}

TEST(BlinkAssembly, FullCapacityEvictsTheOldestBlink) {
  BlinkAssemblyOptions o = options(1e-3, 1);
  o.capacity = 2;
  BlinkAssembler a(o);
  Collected out;
  a.add({0, 1, 0, 1.0}, out);
  a.add({1, 1, 0, 1.0001}, out);
  a.add({2, 1, 0, 1.0002}, out);  // third blink inside the window: no free slot
  ASSERT_EQ(out.blinks.size(), 1u);
  EXPECT_EQ(out.blinks[0].tag, 0);
  EXPECT_EQ(a.stats().evicted, 1u);
  a.flush(out);
  EXPECT_EQ(out.blinks.size(), 3u);
}

TEST(BlinkAssembly, MoreAnchorsThanTheBoundAreCountedAsOverflow) {
  BlinkAssembler a(options(1e-3, 2));
  Collected out;
  for (int i = 0; i < kMaxBlinkArrivals + 3; ++i) a.add({0, 1, i, 1.0}, out);
  a.flush(out);
  ASSERT_EQ(out.blinks.size(), 1u);
  EXPECT_EQ(out.blinks[0].count, kMaxBlinkArrivals);
  EXPECT_EQ(a.stats().overflow, 3u);
}

TEST(BlinkAssembly, InvalidArrivalsAreCounted) {
  BlinkAssembler a(options());
  Collected out;
  a.add({-1, 1, 0, 1.0}, out);
  a.add({0, 1, 0, std::numeric_limits<double>::quiet_NaN()}, out);
  EXPECT_EQ(a.stats().invalid, 2u);
  EXPECT_EQ(a.open_blinks(), 0);
}

// A realistic stream: 3 tags × 300 blinks at 10 Hz, 6 anchors, 10 % of arrivals lost, 5 % duplicated,
// and delivery shuffled by up to 2 ms of network latency (hold = 3 ms). Every blink with enough
// arrivals must come out exactly once with exactly the arrivals that were delivered.
TEST(BlinkAssembly, ShuffledLossyDuplicatedStreamIsAssembledExactly) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0, 1);
  struct Delivery {
    double deliver;
    Arrival a;
  };
  std::vector<Delivery> stream;
  std::map<std::pair<int, uint32_t>, std::set<int>> expected;
  for (int k = 0; k < 300; ++k)
    for (int tag = 0; tag < 3; ++tag) {
      const double t0 = 0.1 * k + 0.03 * tag + 0.001 * u(rng);
      const auto seq = static_cast<uint32_t>(k % 256);  // 8-bit sequence numbers wrap
      std::set<int> got;
      for (int anchor = 0; anchor < 6; ++anchor) {
        if (u(rng) < 0.10) continue;
        const Arrival a{tag, seq, anchor, t0 + 1e-7 * u(rng)};
        stream.push_back({a.t + 0.002 * u(rng), a});
        if (u(rng) < 0.05) stream.push_back({a.t + 0.002 * u(rng), {tag, seq, anchor, a.t + 1e-9}});
        got.insert(anchor);
      }
      if (got.size() >= 3) expected[{tag, static_cast<uint32_t>(k)}] = got;
    }
  std::sort(stream.begin(), stream.end(),
            [](const Delivery& a, const Delivery& b) { return a.deliver < b.deliver; });
  BlinkAssemblyOptions o = options(1e-3, 3);
  o.hold = 3e-3;
  BlinkAssembler asmb(o);
  Collected out;
  for (const auto& d : stream) asmb.add(d.a, out);
  asmb.flush(out);
  ASSERT_EQ(out.blinks.size(), expected.size());
  std::set<std::pair<int, uint32_t>> seen;
  for (const AssembledBlink& b : out.blinks) {
    const int k = static_cast<int>(std::lround((b.t_first - 0.03 * b.tag) / 0.1 - 0.005));
    ASSERT_EQ(static_cast<uint32_t>(k % 256), b.seq);
    const auto it = expected.find({b.tag, static_cast<uint32_t>(k)});
    ASSERT_NE(it, expected.end());
    EXPECT_TRUE(seen.insert(it->first).second);
    std::set<int> anchors(b.anchors.begin(), b.anchors.begin() + b.count);
    EXPECT_EQ(anchors, it->second);
  }
  EXPECT_GT(asmb.stats().duplicates, 0u);
  EXPECT_EQ(asmb.stats().late, 0u);
  EXPECT_EQ(asmb.stats().evicted, 0u);
}

}  // namespace
}  // namespace rtls::ranging
