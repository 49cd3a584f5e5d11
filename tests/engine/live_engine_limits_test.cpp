// What a hostile or broken sender can do to the live engine, and what it may not: a flood of tag ids
// is capped (and the tags already there keep being served), silent tags are forgotten, one absurd
// time does not poison a tag while a real clock jump is followed, repeated and backwards epochs are
// counted, and a sink that throws costs one message, not the worker.
#include <gtest/gtest.h>

#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "live_engine_fixture.hpp"
#include "rtls/engine/live_engine.hpp"
#include "rtls/engine/time_guard.hpp"

namespace rtls::engine {
namespace {

AnchorSet anchors() {
  return AnchorSet({{"A0", {0, 0, 0.5}},
                    {"A1", {10, 0, 2.5}},
                    {"A2", {10, 10, 0.5}},
                    {"A3", {0, 10, 2.5}},
                    {"A4", {5, 5, 4.0}}});
}

Epoch epoch(const std::string& tag, double t, const Vec3& p = {3, 4, 1}) {
  Epoch e;
  e.tag = tag;
  e.t = t;
  const AnchorSet a = anchors();
  for (int i = 0; i < a.size(); ++i) e.ranges.push_back({i, (p - a.position(i)).norm(), 0.01});
  return e;
}

using live_test::one_shot;

struct TimesRecorder : FixSink {
  std::mutex mutex;
  std::map<std::string, std::vector<double>> times;
  std::set<std::string> evicted;
  std::string throw_for;  // on_fix of this tag throws
  void on_fix(const Fix& fix, double) override {
    if (fix.tag == throw_for) throw std::runtime_error("sink failure");
    std::lock_guard lock(mutex);
    times[fix.tag].push_back(fix.t);
  }
  void on_evicted(const std::string& tag) override {
    std::lock_guard lock(mutex);
    evicted.insert(tag);
  }
};

TEST(TimeGuard, OneAbsurdTimeIsDroppedARepeatedJumpIsFollowed) {
  TimeGuardOptions o;
  o.max_jump = 10.0;
  o.confirm = 3;
  TimeLine line;
  EXPECT_EQ(check_time(line, 100.0, o), TimeVerdict::kOk);
  EXPECT_EQ(check_time(line, 1e308, o), TimeVerdict::kImplausible);
  EXPECT_EQ(check_time(line, 100.1, o), TimeVerdict::kOk);  // the stream goes on as if nothing happened
  EXPECT_EQ(line.last, 100.1);
  EXPECT_EQ(check_time(line, 99.0, o), TimeVerdict::kOk);  // slightly late: the assembler's business
  EXPECT_EQ(line.last, 100.1);
  // A gateway reboot: times start again near 0 and stay there.
  EXPECT_EQ(check_time(line, 0.5, o), TimeVerdict::kImplausible);
  EXPECT_EQ(check_time(line, 0.6, o), TimeVerdict::kImplausible);
  EXPECT_EQ(check_time(line, 0.7, o), TimeVerdict::kReanchored);
  EXPECT_EQ(line.last, 0.7);
  EXPECT_EQ(check_time(line, 0.8, o), TimeVerdict::kOk);
  // Scattered garbage never builds a timeline: each suspect starts its own count.
  EXPECT_EQ(check_time(line, 5e6, o), TimeVerdict::kImplausible);
  EXPECT_EQ(check_time(line, -5e6, o), TimeVerdict::kImplausible);
  EXPECT_EQ(check_time(line, 5e6, o), TimeVerdict::kImplausible);
  EXPECT_EQ(check_time(line, 0.9, o), TimeVerdict::kOk);
}

TEST(LiveEngineLimits, AFloodOfNewTagIdsIsCappedAndTheKnownTagsKeepTheirFixes) {
  TimesRecorder rec;
  LiveOptions o;
  o.workers = 2;
  o.max_tags = 20;
  {
    LiveEngine engine(anchors(), {one_shot()}, o, rec);
    for (int k = 0; k < 5; ++k)
      ASSERT_TRUE(engine.submit(epoch("real" + std::to_string(k), 1.0), true, monotonic_now()));
    int refused = 0;
    for (int k = 0; k < 1000; ++k)
      if (!engine.submit(epoch("spoof" + std::to_string(k), 1.0), true, monotonic_now())) ++refused;
    for (int k = 0; k < 5; ++k)
      EXPECT_TRUE(engine.submit(epoch("real" + std::to_string(k), 2.0), true, monotonic_now()));
    engine.drain();
    const LiveCounters c = engine.counters();
    EXPECT_EQ(refused, 1000 - 15);
    EXPECT_EQ(c.tag_limit, static_cast<uint64_t>(refused));
    EXPECT_EQ(c.tags, 20);
    EXPECT_EQ(c.shed, 0u) << "a refused tag is counted once, as tag_limit";
  }
  for (int k = 0; k < 5; ++k) EXPECT_EQ(rec.times["real" + std::to_string(k)].size(), 2u);
}

TEST(LiveEngineLimits, SilentTagsAreForgottenAndTheirPlaceIsFreed) {
  TimesRecorder rec;
  LiveOptions o;
  o.workers = 1;
  o.max_tags = 3;
  o.tag_timeout = 0.2;
  LiveEngine engine(anchors(), {one_shot()}, o, rec);
  for (int k = 0; k < 3; ++k)
    ASSERT_TRUE(engine.submit(epoch("old" + std::to_string(k), 1.0), true, monotonic_now()));
  EXPECT_FALSE(engine.submit(epoch("new", 1.0), true, monotonic_now()));
  for (int i = 0; i < 100 && engine.counters().evicted < 3; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(engine.counters().evicted, 3u);
  EXPECT_TRUE(engine.submit(epoch("new", 1.0), true, monotonic_now()));
  engine.drain();
  std::lock_guard lock(rec.mutex);
  EXPECT_EQ(rec.evicted, (std::set<std::string>{"old0", "old1", "old2"}));
  EXPECT_EQ(rec.times["new"].size(), 1u);
}

TEST(LiveEngineLimits, AnAbsurdTimeDoesNotMakeTheRestOfTheStreamLate) {
  TimesRecorder rec;
  LiveOptions o;
  o.workers = 1;
  o.assembler.max_wait = 10.0;
  LiveEngine engine(anchors(), {one_shot()}, o, rec);
  Epoch part;
  auto send_round = [&](double t) {
    const Epoch e = epoch("T", t);
    for (const auto& r : e.ranges) {  // as parts: through assembly, where "late" lives
      part.clear();
      part.tag = "T";
      part.t = t;
      part.ranges.push_back(r);
      engine.submit(part, false, monotonic_now());
    }
  };
  for (int k = 0; k < 5; ++k) send_round(1.0 + 0.1 * k);
  send_round(1e308);
  for (int k = 5; k < 10; ++k) send_round(1.0 + 0.1 * k);
  engine.drain();
  const LiveCounters c = engine.counters();
  EXPECT_EQ(c.implausible, 5u);  // the five parts of the absurd round
  EXPECT_EQ(c.assembler.late, 0u);
  EXPECT_EQ(c.fixes, 10u);
}

TEST(LiveEngineLimits, AStreamThatStartsWithAnAbsurdTimeRecoversAfterThreeMessages) {
  TimesRecorder rec;
  LiveOptions o;
  o.workers = 1;
  LiveEngine engine(anchors(), {one_shot()}, o, rec);
  engine.submit(epoch("T", 1e308), true, monotonic_now());
  for (int k = 0; k < 10; ++k) engine.submit(epoch("T", 1.0 + 0.1 * k), true, monotonic_now());
  engine.drain();
  const LiveCounters c = engine.counters();
  EXPECT_EQ(c.implausible, 2u);
  EXPECT_EQ(c.time_reanchored, 1u);
  EXPECT_EQ(c.backwards, 0u) << "the re-anchored tag starts a fresh timeline";
  std::lock_guard lock(rec.mutex);
  ASSERT_EQ(rec.times["T"].size(), 9u);  // 1e308 (nothing to compare it with yet), then 1.2 … 1.9
  EXPECT_DOUBLE_EQ(rec.times["T"].front(), 1e308);
  EXPECT_DOUBLE_EQ(rec.times["T"].back(), 1.9);
}

TEST(LiveEngineLimits, RepeatedAndBackwardsEpochsAreCountedAndDropped) {
  TimesRecorder rec;
  LiveOptions o;
  o.workers = 1;
  LiveEngine engine(anchors(), {one_shot()}, o, rec);
  engine.submit(epoch("T", 2.0), true, monotonic_now());
  engine.submit(epoch("T", 2.0), true, monotonic_now());
  engine.submit(epoch("T", 1.5), true, monotonic_now());
  engine.submit(epoch("T", 2.5), true, monotonic_now());
  engine.drain();
  const LiveCounters c = engine.counters();
  EXPECT_EQ(c.duplicate_epochs, 1u);
  EXPECT_EQ(c.backwards, 1u);
  EXPECT_EQ(c.fixes, 2u);
}

TEST(LiveEngineLimits, ASinkThatThrowsCostsOneMessageNotTheWorker) {
  TimesRecorder rec;
  rec.throw_for = "bad";
  LiveOptions o;
  o.workers = 1;
  LiveEngine engine(anchors(), {one_shot()}, o, rec);
  for (int k = 0; k < 3; ++k) {
    engine.submit(epoch("bad", 1.0 + k), true, monotonic_now());
    engine.submit(epoch("good", 1.0 + k), true, monotonic_now());
  }
  engine.drain();
  EXPECT_EQ(engine.counters().worker_errors, 3u);
  std::lock_guard lock(rec.mutex);
  EXPECT_EQ(rec.times["good"].size(), 3u);
}

}  // namespace
}  // namespace rtls::engine
