// NLOS identification in the live engine: a pipeline that names a model classifies the links of
// every epoch from the diagnostics that came with its measurements (whole epochs and parts
// assembled from single messages alike), down-weights the blocked ones, and each fix says so; a
// tag that sends no diagnostics is still solved, counted, and the engine says so once.
#include <gtest/gtest.h>

#include <map>
#include <mutex>

#include "live_engine_fixture.hpp"
#include "rtls/engine/live_engine.hpp"
#include "support/nlos_fixtures.hpp"

namespace rtls::engine {
namespace {

using live_test::box_anchors;
using live_test::Recorder;

LinkDiagnostics registers(int anchor, bool los) { return test::link_registers(anchor, los); }

// Every tag's epochs collect the engine's one-time notices.
struct Notices {
  std::mutex mutex;
  std::vector<std::string> texts;
  void attach(LiveOptions& o) {
    o.notice = [this](const std::string& s) {
      std::lock_guard lock(mutex);
      texts.push_back(s);
    };
  }
};

PipelineSpec with_model() {
  PipelineSpec p;
  p.solver = Method::kGn;
  p.filter.reset();
  p.nlos.model = test::threshold_model();
  p.nlos.model_path = "threshold.json";
  return p;
}

const Vec3 kTruth(3.0, 4.0, 1.2);
constexpr double kExcess = 1.5;  // m the blocked path to A2 is too long

// One round of ranges to every anchor; the range to A2 is blocked (too long) and its registers say so.
Epoch round(const std::string& tag, double t, const AnchorSet& anchors, bool diagnostics) {
  Epoch e;
  e.tag = tag;
  e.t = t;
  for (int a = 0; a < anchors.size(); ++a) {
    e.ranges.push_back({a, (kTruth - anchors.position(a)).norm() + (a == 2 ? kExcess : 0.0), 0.05});
    if (diagnostics) e.diagnostics.push_back(registers(a, a != 2));
  }
  return e;
}

TEST(LiveEngineNlos, BlockedLinksAreDownWeightedAndEveryFixSaysWhichOnes) {
  const AnchorSet anchors = box_anchors();
  Recorder rec;
  LiveOptions o;
  o.workers = 2;
  Notices notices;
  notices.attach(o);
  PipelineSpec plain = with_model();
  plain.nlos = {};
  plain.name = "plain";
  plain.tags = {"P*"};
  PipelineSpec nlos = with_model();
  nlos.name = "nlos";
  {
    LiveEngine engine(anchors, {plain, nlos}, o, rec);
    for (int k = 0; k < 10; ++k) {
      const double t = 1.0 + 0.1 * k;
      ASSERT_TRUE(engine.submit(round("W", t, anchors, true), true, monotonic_now()));  // whole epochs
      ASSERT_TRUE(engine.submit(round("P", t, anchors, true), true, monotonic_now()));  // no model
      // Parts: one message per range, each with its own link's registers.
      const Epoch whole = round("S", t, anchors, true);
      for (size_t i = 0; i < whole.ranges.size(); ++i) {
        Epoch part;
        part.tag = "S";
        part.t = t;
        part.ranges = {whole.ranges[i]};
        part.diagnostics = {whole.diagnostics[i]};
        ASSERT_TRUE(engine.submit(part, false, monotonic_now()));
      }
    }
    engine.drain();
    const LiveCounters c = engine.counters();
    EXPECT_EQ(c.fixes, 30u);
    EXPECT_EQ(c.nlos.judged, 2u * 10u * 5u) << "W and S: 10 epochs of 5 ranges";
    EXPECT_EQ(c.nlos.nlos, 2u * 10u);
    EXPECT_EQ(c.nlos.down_weighted, 2u * 10u);
    EXPECT_EQ(c.nlos.without_diagnostics, 0u);
    EXPECT_EQ(c.nlos.fixes_mitigated, 20u);
  }
  EXPECT_TRUE(notices.texts.empty());
  double plain_error = 0.0;
  for (const Fix& f : rec.fixes["P"]) {
    EXPECT_TRUE(f.channel.empty());
    EXPECT_EQ(f.flags & fix_flag::kNlos, 0u);
    plain_error = std::max(plain_error, (f.p - kTruth).norm());
  }
  EXPECT_GT(plain_error, 0.3) << "the blocked range pulls the unmitigated fix away";
  for (const char* tag : {"W", "S"}) {
    ASSERT_EQ(rec.fixes[tag].size(), 10u) << tag;
    for (const Fix& f : rec.fixes[tag]) {
      EXPECT_LT((f.p - kTruth).norm(), 0.25 * plain_error) << tag;
      EXPECT_NE(f.flags & fix_flag::kNlos, 0u);
      EXPECT_EQ(f.channel.judged, 5);
      EXPECT_EQ(f.channel.nlos, 1);
      EXPECT_EQ(f.channel.down_weighted, 1);
      ASSERT_EQ(f.channel.links.size(), 5u);
      for (const LinkJudgement& l : f.channel.links) {
        EXPECT_EQ(link_channel_name(l.channel), l.anchor == "A2" ? "nlos" : "los") << l.anchor;
        EXPECT_EQ(l.p_los, l.anchor == "A2" ? 0.0 : 1.0);
      }
    }
  }
}

TEST(LiveEngineNlos, WithoutDiagnosticsTheTagIsSolvedCountedAndNoticedOnce) {
  const AnchorSet anchors = box_anchors();
  Recorder rec;
  LiveOptions o;
  o.workers = 2;
  Notices notices;
  notices.attach(o);
  {
    LiveEngine engine(anchors, {with_model()}, o, rec);
    for (int k = 0; k < 6; ++k)
      for (const char* tag : {"N1", "N2"})
        ASSERT_TRUE(engine.submit(round(tag, 1.0 + k, anchors, false), true, monotonic_now()));
    // A record the model cannot read (no preamble count): left alone and named.
    Epoch broken = round("B", 1.0, anchors, true);
    broken.diagnostics[1].rxpacc = kNaN;
    ASSERT_TRUE(engine.submit(broken, true, monotonic_now()));
    engine.drain();
    const LiveCounters c = engine.counters();
    EXPECT_EQ(c.fixes, 13u);
    EXPECT_EQ(c.nlos.without_diagnostics, 2u * 6u * 5u);
    EXPECT_EQ(c.nlos.unreadable, 1u);
    EXPECT_EQ(c.nlos.first_unreadable, "tag B anchor A1 t=1: feature rxpacc is missing");
    EXPECT_EQ(c.nlos.judged, 4u);
  }
  ASSERT_EQ(notices.texts.size(), 1u) << "one notice per pipeline, not per tag or epoch";
  EXPECT_NE(notices.texts[0].find("pipeline 'default'"), std::string::npos) << notices.texts[0];
  EXPECT_NE(notices.texts[0].find("without NLOS identification"), std::string::npos) << notices.texts[0];
  EXPECT_NE(notices.texts[0].find("threshold.json"), std::string::npos) << notices.texts[0];
  for (const char* tag : {"N1", "N2"})
    for (const Fix& f : rec.fixes[tag]) {
      EXPECT_EQ(f.channel.judged, 0);
      EXPECT_EQ(f.channel.without_diagnostics, 5);
      EXPECT_TRUE(f.channel.links.empty());
      EXPECT_EQ(f.flags & fix_flag::kNlos, 0u);
    }
}

}  // namespace
}  // namespace rtls::engine
