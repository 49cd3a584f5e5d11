// Fixed-lag smoothing in the live pipelines (engine/lag_window.hpp): every fix comes out, smoothed
// and exactly as `rtls track --lag` makes it, no earlier than its lag allows, and more accurate than
// the filter's own fixes.
#include <gtest/gtest.h>

#include <random>

#include "live_engine_fixture.hpp"
#include "rtls/engine/pipeline.hpp"
#include "rtls/engine/tracking.hpp"

namespace rtls::engine {
namespace {

using live_test::box_anchors;
using live_test::Recorder;

Vec3 walk(double t) { return {5 + 3 * std::cos(0.35 * t), 5 + 3 * std::sin(0.35 * t), 1.2}; }

std::vector<Epoch> stream(const AnchorSet& a, const std::string& tag, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.1);
  std::vector<Epoch> out;
  for (int k = 0; k < 300; ++k) {
    Epoch e;
    e.t = 0.1 * k;
    e.tag = tag;
    for (int i = 0; i < a.size(); ++i)
      e.ranges.push_back({i, (walk(e.t) - a.position(i)).norm() + n(rng), 0.0, 1.0, kNaN});
    out.push_back(std::move(e));
  }
  return out;
}

PipelineSpec ekf(double lag) {
  PipelineSpec p;
  p.solver = Method::kRobust;
  p.filter = track::FilterKind::kEkf;
  p.tracker.smooth_lag = lag;
  return p;
}

double rmse_after_start(const std::vector<Fix>& fixes) {
  double sum = 0.0;
  int n = 0;
  for (const Fix& f : fixes) {
    if (f.t < 3.0) continue;  // the start-up transient
    sum += (f.p - walk(f.t)).squaredNorm();
    ++n;
  }
  return std::sqrt(sum / std::max(n, 1));
}

TEST(TagPipelineLag, FixesComeOutNoEarlierThanTheirLagAndEveryOneOnce) {
  const AnchorSet a = box_anchors();
  const PipelineSpec spec = ekf(0.5);
  TagPipeline p(spec, a);
  EXPECT_DOUBLE_EQ(p.lag(), 0.5);
  std::vector<Fix> out;
  int delayed = 0;
  for (const Epoch& e : stream(a, "T", 1)) {
    Fix f;
    const char* why = "";
    const PipelineEvent ev = p.process(e, f, why);
    if (ev == PipelineEvent::kDelayed) {
      ++delayed;
      continue;
    }
    ASSERT_EQ(ev, PipelineEvent::kFix) << why;
    do {
      EXPECT_LE(f.t, e.t - 0.5 + 1e-9);  // released once the lag has passed
      EXPECT_TRUE(f.flags & fix_flag::kSmoothed);
      out.push_back(f);
    } while (p.next_ready(f));
  }
  EXPECT_GE(delayed, 5);  // the window fills first (0.5 s at 10 Hz)
  ASSERT_TRUE(p.flush());
  Fix f;
  while (p.next_ready(f)) out.push_back(f);
  EXPECT_FALSE(p.flush());  // nothing held any more
  ASSERT_EQ(out.size(), 300u);
  for (size_t i = 1; i < out.size(); ++i) EXPECT_GT(out[i].t, out[i - 1].t);
}

TEST(LiveEngineLag, EveryFixSmoothedAsTheOfflineRunMakesItAndBetterThanTheFilter) {
  const AnchorSet a = box_anchors();
  const std::vector<std::string> tags{"T1", "T2"};
  std::map<std::string, std::vector<Epoch>> input;
  for (size_t i = 0; i < tags.size(); ++i) input[tags[i]] = stream(a, tags[i], 10 + i);
  auto run_live = [&](double lag, LiveCounters& c) -> std::map<std::string, std::vector<Fix>> {
    Recorder rec;
    LiveOptions o;
    o.workers = 2;
    {
      LiveEngine engine(a, {ekf(lag)}, o, rec);
      for (int k = 0; k < 300; ++k)
        for (const auto& tag : tags)
          EXPECT_TRUE(engine.submit(input[tag][static_cast<size_t>(k)], true, monotonic_now()));
      engine.drain();
      c = engine.counters();
    }
    return rec.fixes;
  };
  LiveCounters lagged_c, filter_c;
  auto lagged = run_live(0.5, lagged_c);
  auto filtered = run_live(0.0, filter_c);
  EXPECT_EQ(lagged_c.fixes, 600u);
  EXPECT_EQ(lagged_c.delayed, 0u);  // the drain gave out what the windows held
  EXPECT_EQ(filter_c.fixes, 600u);
  for (const auto& tag : tags) {
    const auto& got = lagged[tag];
    ASSERT_EQ(got.size(), 300u) << tag;
    // The same fixes as the streaming run of `rtls track --lag 0.5`.
    track::TrackerOptions o = ekf(0.5).tracker;
    o.filter = track::FilterKind::kEkf;
    o.init_method = Method::kRobust;
    std::vector<Fix> offline;
    track_epochs(input[tag], a, o, [&](const Fix& f) { offline.push_back(f); }, {});
    ASSERT_EQ(offline.size(), got.size());
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_DOUBLE_EQ(got[i].t, offline[i].t);
      EXPECT_LT((got[i].p - offline[i].p).norm(), 1e-9) << tag << " fix " << i;
      EXPECT_TRUE(got[i].flags & fix_flag::kSmoothed);
      EXPECT_TRUE(got[i].cov.allFinite());
    }
    EXPECT_LT(rmse_after_start(got), 0.9 * rmse_after_start(filtered[tag])) << tag;
  }
}

}  // namespace
}  // namespace rtls::engine
