#include "rtls/engine/live_engine.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <map>
#include <mutex>
#include <random>

#include "live_engine_fixture.hpp"

namespace rtls::engine {
namespace {

using live_test::box_anchors;
using live_test::Recorder;

Vec3 truth(int tag, int k) { return {2.0 + 0.5 * tag + 0.01 * k, 3.0 + 0.02 * k, 1.0 + 0.1 * tag}; }

using live_test::one_shot;

TEST(LiveEngine, EveryEpochOfEveryTagBecomesAnExactFixInOrder) {
  const AnchorSet anchors = box_anchors();
  Recorder rec;
  LiveOptions o;
  o.workers = 2;
  o.assembler.max_wait = 10.0;  // close rounds by the next round only: deterministic
  constexpr int kTags = 7, kRounds = 40;
  {
    LiveEngine engine(anchors, {one_shot()}, o, rec);
    Epoch part;
    for (int k = 0; k < kRounds; ++k)
      for (int tag = 0; tag < kTags; ++tag) {
        part.tag = "T" + std::to_string(tag);
        for (int a = 0; a < anchors.size(); ++a) {  // one message per anchor, as anchors report
          part.clear();
          part.t = 0.1 * k + 0.0001 * a;
          part.ranges.push_back({a, (truth(tag, k) - anchors.position(a)).norm(), 0.01});
          ASSERT_TRUE(engine.submit(part, false, monotonic_now()));
        }
      }
    engine.drain();
    const LiveCounters c = engine.counters();
    EXPECT_EQ(c.submitted, static_cast<uint64_t>(kTags * kRounds * anchors.size()));
    EXPECT_EQ(c.epochs, static_cast<uint64_t>(kTags * kRounds));
    EXPECT_EQ(c.fixes, c.epochs);
    EXPECT_EQ(c.shed + c.solve_failed + c.assembler.late + c.assembler.duplicate, 0u);
    EXPECT_EQ(c.tags, kTags);
  }
  ASSERT_EQ(rec.fixes.size(), static_cast<size_t>(kTags));
  for (int tag = 0; tag < kTags; ++tag) {
    const auto& f = rec.fixes["T" + std::to_string(tag)];
    ASSERT_EQ(f.size(), static_cast<size_t>(kRounds));
    for (int k = 0; k < kRounds; ++k) {
      EXPECT_NEAR((f[static_cast<size_t>(k)].p - truth(tag, k)).norm(), 0.0, 1e-6);
      EXPECT_EQ(f[static_cast<size_t>(k)].n_meas, anchors.size());
      EXPECT_TRUE(f[static_cast<size_t>(k)].cov.allFinite());
      if (k) {
        EXPECT_GT(f[static_cast<size_t>(k)].t, f[static_cast<size_t>(k) - 1].t);
      }
    }
  }
}

// A sink that blocks until released: the queue fills and the engine must shed, and say so.
struct Gate : FixSink {
  std::mutex mutex;
  std::condition_variable cv;
  bool open = false;
  int fixes = 0;
  void on_fix(const Fix&, double) override {
    std::unique_lock lock(mutex);
    cv.wait(lock, [&] { return open; });
    ++fixes;
  }
};

TEST(LiveEngine, AFullQueueShedsAndCountsWhatItRefused) {
  const AnchorSet anchors = box_anchors();
  Gate gate;
  LiveOptions o;
  o.workers = 1;
  o.queue_capacity = 8;
  LiveEngine engine(anchors, {one_shot()}, o, gate);
  Epoch e;
  e.tag = "T";
  for (int a = 0; a < anchors.size(); ++a)
    e.ranges.push_back({a, (truth(0, 0) - anchors.position(a)).norm()});
  int accepted = 0, refused = 0;
  for (int k = 0; k < 100; ++k) {
    e.t = k;
    (engine.submit(e, true, monotonic_now()) ? accepted : refused)++;
  }
  EXPECT_GT(refused, 0);
  {
    std::lock_guard lock(gate.mutex);
    gate.open = true;
  }
  gate.cv.notify_all();
  engine.drain();
  const LiveCounters c = engine.counters();
  EXPECT_EQ(c.shed, static_cast<uint64_t>(refused));
  EXPECT_EQ(c.submitted, static_cast<uint64_t>(accepted));
  EXPECT_EQ(c.fixes, static_cast<uint64_t>(accepted));
  EXPECT_EQ(gate.fixes, accepted);
}

TEST(LiveEngine, TagsOfNoPipelineAndUnsolvableEpochsAreCounted) {
  const AnchorSet anchors = box_anchors();
  Recorder rec;
  PipelineSpec p = one_shot();
  p.tags = {"FF*"};
  LiveEngine engine(anchors, {p}, {}, rec);
  Epoch e;
  e.t = 1.0;
  e.tag = "asset-1";
  for (int a = 0; a < anchors.size(); ++a)
    e.ranges.push_back({a, (truth(0, 0) - anchors.position(a)).norm()});
  engine.submit(e, true, monotonic_now());
  e.tag = "FF1";
  e.ranges.resize(2);  // too few for a 3D fix
  engine.submit(e, true, monotonic_now());
  engine.drain();
  const LiveCounters c = engine.counters();
  EXPECT_EQ(c.unmatched, 1u);
  EXPECT_EQ(c.solve_failed, 1u);
  EXPECT_EQ(c.fixes, 0u);
}

TEST(LiveEngine, TrackingPipelineKeepsOneFilterPerTag) {
  const AnchorSet anchors = box_anchors();
  Recorder rec;
  PipelineSpec p;
  p.solver = Method::kGn;
  p.filter = track::FilterKind::kEkf;
  p.solve.noise.range_sigma = 0.02;
  LiveEngine engine(anchors, {p}, {}, rec);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.02);
  Epoch e;
  for (int k = 0; k < 50; ++k)
    for (int tag = 0; tag < 2; ++tag) {
      e.clear();
      e.tag = "T" + std::to_string(tag);
      e.t = 0.1 * k;
      for (int a = 0; a < anchors.size(); ++a)
        e.ranges.push_back({a, (truth(tag, k) - anchors.position(a)).norm() + n(rng)});
      engine.submit(e, true, monotonic_now());
    }
  engine.drain();
  for (int tag = 0; tag < 2; ++tag) {
    const auto& f = rec.fixes["T" + std::to_string(tag)];
    ASSERT_GE(f.size(), 45u);
    EXPECT_EQ(f.back().method, Method::kEkf);
    EXPECT_LT((f.back().p - truth(tag, 49)).norm(), 0.1);
  }
}

TEST(PipelineMatch, PatternsAndOrder) {
  EXPECT_TRUE(tag_matches("*", "x"));
  EXPECT_TRUE(tag_matches("FF*", "FF12"));
  EXPECT_FALSE(tag_matches("FF*", "F1"));
  EXPECT_TRUE(tag_matches("T7", "T7"));
  EXPECT_FALSE(tag_matches("T7", "T70"));
  std::vector<PipelineSpec> specs(2);
  specs[0].tags = {"FF*"};
  specs[1].tags = {"*"};
  EXPECT_EQ(match_pipeline(specs, "FF3"), 0);
  EXPECT_EQ(match_pipeline(specs, "asset"), 1);
  specs.pop_back();
  EXPECT_EQ(match_pipeline(specs, "asset"), -1);
}

}  // namespace
}  // namespace rtls::engine
