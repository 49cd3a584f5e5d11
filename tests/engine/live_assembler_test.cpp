#include "rtls/engine/live_assembler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace rtls::engine {
namespace {

struct Collect : EpochSink {
  std::vector<Epoch> epochs;
  std::vector<double> arrivals;
  void on_epoch(const Epoch& e, double arrival) override {
    epochs.push_back(e);
    arrivals.push_back(arrival);
  }
};

Epoch range_part(const std::string& tag, double t, int anchor, double range) {
  Epoch e;
  e.tag = tag;
  e.t = t;
  e.ranges.push_back({anchor, range});
  return e;
}

TEST(LiveAssembler, CollectsOneRoundAndClosesItWhenTheNextBegins) {
  LiveAssembler a({0.005, 1.0});
  Collect out;
  a.add(range_part("T", 1.000, 0, 3.0), 10.0, out);
  a.add(range_part("T", 1.002, 1, 4.0), 10.1, out);
  a.add(range_part("T", 1.004, 2, 5.0), 10.2, out);
  EXPECT_TRUE(out.epochs.empty());
  a.add(range_part("T", 1.100, 0, 3.1), 10.3, out);  // next round
  ASSERT_EQ(out.epochs.size(), 1u);
  const Epoch& e = out.epochs[0];
  EXPECT_EQ(e.tag, "T");
  ASSERT_EQ(e.ranges.size(), 3u);
  EXPECT_EQ(e.ranges[1].anchor, 1);
  EXPECT_DOUBLE_EQ(e.ranges[2].range, 5.0);
  EXPECT_NEAR(e.t, 1.002, 1e-12);  // the mean of the part times
  EXPECT_DOUBLE_EQ(out.arrivals[0], 10.2);
  EXPECT_EQ(a.counters().epochs, 1u);
  EXPECT_EQ(a.counters().measurements, 4u);
  EXPECT_EQ(a.open_epochs(), 1);
}

TEST(LiveAssembler, DropsAndCountsLateAndDuplicateMeasurements) {
  LiveAssembler a({0.005, 1.0});
  Collect out;
  a.add(range_part("T", 2.0, 0, 3.0), 0.0, out);
  a.add(range_part("T", 2.001, 0, 3.5), 0.0, out);  // anchor 0 again in the same round
  a.add(range_part("T", 2.2, 1, 4.0), 0.0, out);    // closes round 1
  a.add(range_part("T", 2.001, 1, 4.0), 0.0, out);  // belongs to the round already solved
  a.flush(out);
  ASSERT_EQ(out.epochs.size(), 2u);
  EXPECT_EQ(out.epochs[0].ranges.size(), 1u);
  EXPECT_DOUBLE_EQ(out.epochs[0].ranges[0].range, 3.0);  // the first one is kept
  EXPECT_EQ(a.counters().duplicate, 1u);
  EXPECT_EQ(a.counters().late, 1u);
  EXPECT_EQ(a.counters().measurements, 2u);
}

TEST(LiveAssembler, AcceptsOutOfOrderPartsWithinTheWindow) {
  LiveAssembler a({0.010, 1.0});
  Collect out;
  a.add(range_part("T", 5.004, 1, 4.0), 0.0, out);
  a.add(range_part("T", 5.000, 0, 3.0), 0.0, out);  // earlier, but the same round
  a.add(range_part("T", 4.990, 2, 3.0), 0.0, out);  // more than a window before the first: late
  a.flush(out);
  ASSERT_EQ(out.epochs.size(), 1u);
  EXPECT_EQ(out.epochs[0].ranges.size(), 2u);
  EXPECT_EQ(a.counters().out_of_order, 1u);
  EXPECT_EQ(a.counters().late, 1u);
}

TEST(LiveAssembler, ExpiresEpochsThatWaitedTooLong) {
  LiveAssembler a({0.005, 0.020});
  Collect out;
  a.add(range_part("A", 1.0, 0, 3.0), 100.000, out);
  a.add(range_part("B", 1.0, 0, 3.0), 100.015, out);
  a.expire(100.019, out);
  EXPECT_TRUE(out.epochs.empty());
  a.expire(100.021, out);
  ASSERT_EQ(out.epochs.size(), 1u);
  EXPECT_EQ(out.epochs[0].tag, "A");
  a.expire(100.036, out);
  ASSERT_EQ(out.epochs.size(), 2u);
  EXPECT_EQ(out.epochs[1].tag, "B");
}

TEST(LiveAssembler, TagsAreAssembledIndependently) {
  LiveAssembler a({0.005, 1.0});
  Collect out;
  for (int k = 0; k < 3; ++k) {
    a.add(range_part("A", 1.0 + 0.001 * k, k, 1.0 + k), 0.0, out);
    a.add(range_part("B", 7.0 + 0.001 * k, k, 2.0 + k), 0.0, out);
  }
  a.flush(out);
  ASSERT_EQ(out.epochs.size(), 2u);
  for (const auto& e : out.epochs) EXPECT_EQ(e.ranges.size(), 3u);
}

TEST(LiveAssembler, AFullEpochIsClosedAndTheRestStartsTheNext) {
  LiveAssembler a({1.0, 1.0});
  Collect out;
  for (int k = 0; k < kMaxMeasurements + 5; ++k) a.add(range_part("T", 1.0, k, 1.0), 0.0, out);
  a.flush(out);
  ASSERT_EQ(out.epochs.size(), 2u);
  EXPECT_EQ(out.epochs[0].ranges.size(), static_cast<size_t>(kMaxMeasurements));
  EXPECT_EQ(out.epochs[1].ranges.size(), 5u);
  EXPECT_EQ(a.counters().full, 1u);
  EXPECT_EQ(a.counters().measurements, static_cast<uint64_t>(kMaxMeasurements + 5));
}

TEST(LiveAssembler, AnEpochThatHeardEveryAnchorClosesAtOnce) {
  AssemblerOptions o{0.005, 10.0, 3};
  LiveAssembler a(o);
  Collect out;
  a.add(range_part("T", 1.0, 0, 1.0), 0.0, out);
  a.add(range_part("T", 1.0, 2, 1.0), 0.0, out);
  EXPECT_TRUE(out.epochs.empty());
  a.add(range_part("T", 1.001, 1, 1.0), 0.0, out);
  ASSERT_EQ(out.epochs.size(), 1u);
  Epoch tdoa;
  tdoa.tag = "U";
  tdoa.t = 2.0;
  tdoa.tdoas.push_back({0, 1, 0.5});
  a.add(tdoa, 0.0, out);
  tdoa.tdoas[0].anchor_b = 2;
  a.add(tdoa, 0.0, out);  // two TDOAs against the reference cover three anchors
  ASSERT_EQ(out.epochs.size(), 2u);
  EXPECT_EQ(out.epochs[1].tdoas.size(), 2u);
  EXPECT_EQ(a.counters().complete, 2u);
}

TEST(LiveAssembler, RejectsPartsWithoutTimeOrTag) {
  LiveAssembler a;
  Collect out;
  a.add(range_part("T", std::nan(""), 0, 1.0), 0.0, out);
  a.add(range_part("", 1.0, 0, 1.0), 0.0, out);
  a.flush(out);
  EXPECT_TRUE(out.epochs.empty());
  EXPECT_EQ(a.counters().invalid, 2u);
}

TEST(LiveAssembler, ACompleteEpochMakesOlderPartsLate) {
  LiveAssembler a;
  Collect out;
  a.add(range_part("T", 1.0, 0, 1.0), 0.0, out);
  a.flush(out);
  a.note_complete("T", 3.0);
  a.add(range_part("T", 2.5, 0, 1.0), 0.0, out);
  a.add(range_part("T", 3.5, 0, 1.0), 0.0, out);
  a.flush(out);
  EXPECT_EQ(a.counters().late, 1u);
  EXPECT_EQ(out.epochs.size(), 2u);
}

}  // namespace
}  // namespace rtls::engine
