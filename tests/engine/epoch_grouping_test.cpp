// Tests of engine/epoch_grouping: records of several tags into per-tag epochs, windows, overflow.

#include "rtls/engine/epoch_grouping.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <span>

#include "rtls/io/anchors_io.hpp"
#include "rtls/io/importers.hpp"
#include "support/test_support.hpp"

namespace rtls::engine {
namespace {

io::MeasRecord range(double t, const std::string& tag, int anchor, double r = 1.0) {
  return {t, tag, RangeMeas{anchor, r, 0.0}, 0};
}

TEST(EpochGrouping, ExactTimesPerTagWithInterleavedTags) {
  std::vector<io::MeasRecord> recs{range(0.0, "a", 0), range(0.0, "b", 0), range(0.0, "a", 1),
                                   range(0.1, "b", 1), range(0.0, "b", 2),  // b goes back: new epoch
                                   range(0.2, "a", 2), range(0.2, "a", 3)};
  io::Diagnostics diag;
  const auto epochs = group_epochs(recs, diag);
  ASSERT_EQ(epochs.size(), 5u);
  // Ordered by t; equal t by first record.
  EXPECT_EQ(epochs[0].tag, "a");
  EXPECT_EQ(epochs[0].ranges.size(), 2u);
  EXPECT_EQ(epochs[1].tag, "b");
  EXPECT_EQ(epochs[1].t, 0.0);
  EXPECT_EQ(epochs[1].ranges.size(), 1u);
  EXPECT_EQ(epochs[2].tag, "b");
  EXPECT_EQ(epochs[2].t, 0.0);
  EXPECT_EQ(epochs[2].ranges[0].anchor, 2);
  EXPECT_EQ(epochs[3].t, 0.1);
  EXPECT_EQ(epochs[4].t, 0.2);
  EXPECT_EQ(epochs[4].ranges.size(), 2u);
  EXPECT_TRUE(diag.empty());
}

TEST(EpochGrouping, MixedKindsInOneEpoch) {
  std::vector<io::MeasRecord> recs{
      range(1.0, "t", 0), {1.0, "t", TdoaMeas{0, 1, 0.5}, 0}, {1.0, "t", AoaMeas{2, 0.1, 1.2}, 0}};
  io::Diagnostics diag;
  const auto epochs = group_epochs(recs, diag);
  ASSERT_EQ(epochs.size(), 1u);
  EXPECT_EQ(epochs[0].ranges.size(), 1u);
  EXPECT_EQ(epochs[0].tdoas.size(), 1u);
  EXPECT_EQ(epochs[0].aoas.size(), 1u);
  EXPECT_EQ(epochs[0].count(), 3);
}

TEST(EpochGrouping, WindowStartsNewEpochAfterW) {
  // W = 0.1: [0, 0.05, 0.1] | [0.15, 0.2] | [0.3]  (0.1 − 0 = W stays in; 0.2 − 0.15 ≤ W)
  std::vector<io::MeasRecord> recs{range(0.0, "t", 0),  range(0.05, "t", 1), range(0.1, "t", 2),
                                   range(0.15, "t", 0), range(0.2, "t", 1),  range(0.3, "t", 2)};
  io::Diagnostics diag;
  auto epochs = group_epochs(recs, diag, {.window = 0.1});
  ASSERT_EQ(epochs.size(), 3u);
  EXPECT_EQ(epochs[0].count(), 3);
  EXPECT_DOUBLE_EQ(epochs[0].t, 0.05);  // mean
  EXPECT_EQ(epochs[1].count(), 2);
  EXPECT_DOUBLE_EQ(epochs[1].t, 0.175);
  EXPECT_EQ(epochs[2].t, 0.3);
  epochs = group_epochs(recs, diag, {.window = 0.1, .time = EpochTime::kLast});
  ASSERT_EQ(epochs.size(), 3u);
  EXPECT_EQ(epochs[0].t, 0.1);
  EXPECT_EQ(epochs[1].t, 0.2);
}

TEST(EpochGrouping, WindowIsPerTag) {
  std::vector<io::MeasRecord> recs{range(0.0, "a", 0),  range(0.01, "b", 0), range(0.04, "a", 1),
                                   range(0.08, "b", 1), range(0.12, "a", 2), range(0.13, "b", 2)};
  io::Diagnostics diag;
  const auto epochs = group_epochs(recs, diag, {.window = 0.1});
  // a: [0, 0.04] [0.12]; b: [0.01, 0.08] [0.13]
  ASSERT_EQ(epochs.size(), 4u);
  EXPECT_EQ(epochs[0].tag, "a");
  EXPECT_DOUBLE_EQ(epochs[0].t, 0.02);
  EXPECT_EQ(epochs[1].tag, "b");
  EXPECT_DOUBLE_EQ(epochs[1].t, 0.045);
  EXPECT_EQ(epochs[2].tag, "a");
  EXPECT_EQ(epochs[3].tag, "b");
}

TEST(EpochGrouping, MeanOfEqualTimesIsExact) {
  std::vector<io::MeasRecord> recs;
  for (int i = 0; i < 7; ++i) recs.push_back(range(0.1, "t", i % 3));
  io::Diagnostics diag;
  const auto epochs = group_epochs(recs, diag);
  ASSERT_EQ(epochs.size(), 1u);
  EXPECT_EQ(epochs[0].t, 0.1);
}

TEST(EpochGrouping, OverflowIsSplitEvenlyAndReported) {
  std::vector<io::MeasRecord> recs;
  const int n = kMaxMeasurements + 10;
  for (int i = 0; i < n; ++i) recs.push_back({2.0, "big", RangeMeas{i % 4, static_cast<double>(i), 0.0}, 40});
  recs.push_back(range(3.0, "big", 0));
  io::Diagnostics diag;
  const auto epochs = group_epochs(recs, diag);
  ASSERT_EQ(epochs.size(), 3u);
  EXPECT_EQ(epochs[0].count() + epochs[1].count(), n);  // nothing dropped
  EXPECT_EQ(epochs[0].count(), n / 2);
  EXPECT_LE(epochs[1].count(), kMaxMeasurements);
  EXPECT_EQ(epochs[0].ranges.front().range, 0.0);  // order kept
  EXPECT_EQ(epochs[1].ranges.front().range, n / 2);
  EXPECT_EQ(epochs[1].t, 2.0);
  ASSERT_EQ(diag.issues().size(), 1u);
  EXPECT_EQ(diag.issues()[0].kind, io::IssueKind::kEpochSplit);
  EXPECT_EQ(diag.issues()[0].line, 40);
  EXPECT_EQ(diag.warnings(), 1);
  EXPECT_EQ(diag.errors(), 0);
}

TEST(EpochGrouping, ExactlyMaxIsNotSplit) {
  std::vector<io::MeasRecord> recs;
  for (int i = 0; i < kMaxMeasurements; ++i) recs.push_back(range(1.0, "t", i % 4));
  io::Diagnostics diag(io::Policy::kStrict);  // a split is a warning: strict does not throw
  EXPECT_EQ(group_epochs(recs, diag).size(), 1u);
  recs.push_back(range(1.0, "t", 0));
  EXPECT_EQ(group_epochs(recs, diag).size(), 2u);
}

TEST(EpochGroupingRealData, BielefeldM2rGivesOneEpochPerRow) {
  const auto data = rtls::test::shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto dir = data / "bielefeld-twr" / "lab";
  io::Diagnostics diag(io::Policy::kStrict);
  const AnchorSet anchors = io::read_anchors(dir / "anchors.csv", diag);
  const auto recs = io::read_measurements(dir / "m2r.ranges.csv", anchors, diag, io::Format::kBielefeldTwr);
  const auto epochs = group_epochs(recs, diag);
  ASSERT_EQ(epochs.size(), 690u);
  for (const auto& e : epochs) {
    EXPECT_EQ(e.ranges.size(), 4u);
    EXPECT_EQ(e.tag, "0");
    for (int k = 0; k < 4; ++k) EXPECT_EQ(e.ranges[static_cast<size_t>(k)].anchor, k);
  }
  EXPECT_EQ(epochs.front().t, 0.0);
  EXPECT_EQ(epochs[1].t, 0.107);
  EXPECT_EQ(epochs[0].ranges[1].range, 3.466);
  EXPECT_TRUE(diag.empty());
}

TEST(EpochGroupingRealData, UtilTraj1WithWindow) {
  const auto data = rtls::test::shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto dir = data / "util-tdoa";
  io::Diagnostics diag(io::Policy::kStrict);
  const AnchorSet anchors = io::read_anchors(dir / "anchors.csv", diag);
  const auto recs = io::read_measurements(dir / "0425-traj1.tdoa.csv", anchors, diag);
  // Every record has its own t: exact grouping gives one epoch per record.
  EXPECT_EQ(group_epochs(recs, diag).size(), 16571u);
  const auto epochs = group_epochs(recs, diag, {.window = 0.05});
  int total = 0;
  for (size_t i = 0; i < epochs.size(); ++i) {
    total += epochs[i].count();
    EXPECT_LE(epochs[i].count(), kMaxMeasurements);
    if (i > 0) {
      EXPECT_LE(epochs[i - 1].t, epochs[i].t);
    }
  }
  EXPECT_EQ(total, 16571);
  EXPECT_GT(epochs.size(), 45.4 / 0.06);
  EXPECT_LT(epochs.size(), 45.4 / 0.05 + 10);
}

// Streaming: the grouper fed one record at a time, told the input is in time order across tags.
struct Streamed {
  std::vector<Epoch> epochs;
  size_t max_held = 0;
};

Streamed stream(std::span<const io::MeasRecord> recs, io::Diagnostics& diag, GroupingOptions o) {
  o.time_ordered = true;
  Streamed out;
  EpochGrouper g(diag, o, [&](Epoch&& e) { out.epochs.push_back(std::move(e)); });
  for (const auto& r : recs) {
    g.add(r);
    out.max_held = std::max(out.max_held, g.held());
  }
  g.finish();
  return out;
}

void expect_same(const std::vector<Epoch>& a, const std::vector<Epoch>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].tag, b[i].tag) << i;
    EXPECT_EQ(a[i].t, b[i].t) << i;
    ASSERT_EQ(a[i].ranges.size(), b[i].ranges.size()) << i;
    for (size_t k = 0; k < a[i].ranges.size(); ++k) {
      EXPECT_EQ(a[i].ranges[k].anchor, b[i].ranges[k].anchor);
      EXPECT_EQ(a[i].ranges[k].range, b[i].ranges[k].range);
    }
  }
}

/// Several tags in time order with rounds of random size (some beyond kMaxMeasurements, so split),
/// times on a coarse grid so that tags share times and windows catch several rounds.
std::vector<io::MeasRecord> random_ordered_stream(uint64_t seed, int rounds) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> tag(0, 6), size(1, 8), big(0, 40);
  std::vector<io::MeasRecord> recs;
  double t = 0.0;
  for (int k = 0; k < rounds; ++k) {
    t += 0.01 * std::uniform_int_distribution<int>(0, 3)(rng);
    const std::string id = "T" + std::to_string(tag(rng));
    const int n = big(rng) == 0 ? kMaxMeasurements + 5 : size(rng);
    for (int i = 0; i < n; ++i) recs.push_back(range(t, id, i % 8, 0.001 * static_cast<double>(recs.size())));
  }
  return recs;
}

TEST(EpochGrouper, StreamingGivesTheSameEpochsInTheSameOrderAsTheBatch) {
  for (const uint64_t seed : {1u, 2u, 3u}) {
    const auto recs = random_ordered_stream(seed, 3000);
    for (const GroupingOptions& o : {GroupingOptions{}, GroupingOptions{.window = 0.025},
                                     GroupingOptions{.window = 0.05, .time = EpochTime::kLast}}) {
      io::Diagnostics batch_diag, stream_diag;
      const auto batch = group_epochs(recs, batch_diag, o);
      const auto streamed = stream(recs, stream_diag, o);
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " window " << o.window);
      expect_same(streamed.epochs, batch);
      EXPECT_EQ(stream_diag.count(io::IssueKind::kEpochSplit), batch_diag.count(io::IssueKind::kEpochSplit));
      EXPECT_GT(batch_diag.count(io::IssueKind::kEpochSplit), 0);
      EXPECT_EQ(stream_diag.count(io::IssueKind::kOutOfOrder), 0);
    }
  }
}

TEST(EpochGrouper, StreamingHoldsOnlyTheOpenWindowWhateverTheLength) {
  const auto short_run = random_ordered_stream(7, 1000);
  const auto long_run = random_ordered_stream(7, 20000);
  io::Diagnostics diag;
  const GroupingOptions o{.window = 0.05};
  const size_t held_short = stream(short_run, diag, o).max_held;
  const size_t held_long = stream(long_run, diag, o).max_held;
  // At most every tag's open window plus what waits behind it; not the file.
  EXPECT_LT(held_long, 7u * 6u * static_cast<size_t>(kMaxMeasurements));
  EXPECT_LT(held_long, long_run.size() / 50);
  EXPECT_GT(held_short, 0u);
}

TEST(EpochGrouper, WithoutTimeOrderEverythingWaitsForTheEnd) {
  const auto recs = random_ordered_stream(5, 200);
  io::Diagnostics diag;
  size_t emitted = 0;
  EpochGrouper g(diag, {}, [&](Epoch&&) { ++emitted; });
  for (const auto& r : recs) g.add(r);
  EXPECT_EQ(emitted, 0u);
  EXPECT_GT(g.held(), 0u);
  g.finish();
  EXPECT_EQ(emitted, group_epochs(recs, diag).size());
  EXPECT_EQ(g.held(), 0u);
}

TEST(EpochGrouper, ARecordOutOfTimeOrderIsGroupedAndWarnedOncePerTag) {
  // A file sorted by tag instead of time: b's records are all earlier than a's last one.
  std::vector<io::MeasRecord> recs{range(0.0, "a", 0), range(1.0, "a", 0), range(2.0, "a", 0),
                                   range(0.5, "b", 0), range(0.5, "b", 1), range(1.5, "b", 0)};
  io::Diagnostics diag;
  const auto streamed = stream(recs, diag, {});
  EXPECT_EQ(diag.count(io::IssueKind::kOutOfOrder), 1);
  EXPECT_EQ(diag.errors(), 0);
  ASSERT_EQ(streamed.epochs.size(), 5u);
  int measurements = 0;
  for (const auto& e : streamed.epochs) measurements += e.count();
  EXPECT_EQ(measurements, 6);
  // b at 0.5 with both of its records, but after a's epoch at 1 (already passed on); the rest in order.
  EXPECT_EQ(streamed.epochs[1].t, 1.0);
  EXPECT_EQ(streamed.epochs[2].tag, "b");
  EXPECT_EQ(streamed.epochs[2].t, 0.5);
  EXPECT_EQ(streamed.epochs[2].ranges.size(), 2u);
  EXPECT_EQ(streamed.epochs[3].t, 1.5);
  EXPECT_EQ(streamed.epochs[4].t, 2.0);
}

TEST(EpochGroupingRealData, UtilTraj1StreamedEqualsTheBatch) {
  const auto data = rtls::test::shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto dir = data / "util-tdoa";
  io::Diagnostics diag(io::Policy::kStrict);
  const AnchorSet anchors = io::read_anchors(dir / "anchors.csv", diag);
  std::vector<io::MeasRecord> recs;
  io::read_measurements(dir / "0425-traj1.tdoa.csv", anchors, diag, std::nullopt,
                        [&](io::MeasRecord&& r) { recs.push_back(std::move(r)); });
  EXPECT_EQ(recs.size(), 16571u);
  const auto streamed = stream(recs, diag, {.window = 0.05});
  expect_same(streamed.epochs, group_epochs(recs, diag, {.window = 0.05}));
  EXPECT_LT(streamed.max_held, 2u * static_cast<size_t>(kMaxMeasurements));
}

}  // namespace
}  // namespace rtls::engine
