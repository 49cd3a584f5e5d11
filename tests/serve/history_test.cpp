#include "rtls/serve/history.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <thread>

#include "support/test_support.hpp"

namespace rtls::serve {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A fix whose every field depends on i, with values that are hard to store exactly (thirds, tiny and huge
// magnitudes, NaN residual, zero z row as in fixed-height mode).
Fix make_fix(int i, const std::string& tag = "T1") {
  Fix f;
  f.tag = tag;
  f.t = 1765670400.0 + i / 3.0;
  f.p = Vec3(i / 7.0, -i * 1e-9, 1e300 / (i + 1));
  f.cov << 1.0 / 3.0 + i, 1e-310, 0.0, 1e-310, 2.0 / 3.0, 0.0, 0.0, 0.0, 0.0;
  if (i % 2) f.cov(2, 2) = 0.0421 * i, f.cov(0, 2) = f.cov(2, 0) = -1e-5;
  const auto names = method_names();
  f.method = *method_from_name(names[static_cast<size_t>(i) % names.size()]);
  f.n_meas = i % 17;
  f.residual = i % 3 == 0 ? std::numeric_limits<double>::quiet_NaN() : 0.1 * i;
  f.iterations = i % 50;
  f.flags = static_cast<uint32_t>(i * 2654435761u) & 0x7fffu;
  for (int k = 0; k < i % 5; ++k) f.anchors.push_back("A" + std::to_string(k * i));
  return f;
}

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

void expect_same_fix(const Fix& a, const Fix& b) {
  EXPECT_EQ(a.tag, b.tag);
  EXPECT_TRUE(same(a.t, b.t)) << a.t << " vs " << b.t;
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(same(a.p(k), b.p(k))) << "p(" << k << ")";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(same(a.cov(r, c), b.cov(r, c))) << "cov(" << r << "," << c << ")";
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.n_meas, b.n_meas);
  EXPECT_TRUE(same(a.residual, b.residual));
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.flags, b.flags);
  EXPECT_EQ(a.anchors, b.anchors);
}

HistoryOptions options(const std::string& name) {
  HistoryOptions o;
  o.path = test::scratch_dir(name) / "history.db";
  o.flush_interval = 0.02;
  return o;
}

std::string integrity(const std::filesystem::path& path) {
  sqlite3* db = nullptr;
  std::string result = "cannot open";
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &s, nullptr) == SQLITE_OK &&
        sqlite3_step(s) == SQLITE_ROW)
      result = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    sqlite3_finalize(s);
  }
  sqlite3_close(db);
  return result;
}

TEST(History, RoundTripIsExact) {
  auto o = options("history_roundtrip");
  const int n = 64;  // covers every method name several times
  {
    History h(o);
    for (int i = 0; i < n; ++i) ASSERT_TRUE(h.push(make_fix(i), i % 4 - 1));
    h.flush();
    const auto c = h.counters();
    EXPECT_EQ(c.queued, uint64_t(n));
    EXPECT_EQ(c.committed, uint64_t(n));
    EXPECT_EQ(c.errors, 0u);
  }
  History h(o);  // a restart keeps everything
  const auto rows = h.query("", -kInf, kInf, 0);
  ASSERT_EQ(rows.size(), size_t(n));
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE(i);
    expect_same_fix(rows[i].fix, make_fix(i));
    EXPECT_EQ(rows[i].floor, i % 4 - 1);
    EXPECT_GT(rows[i].stored, 1.7e9);
  }
}

TEST(History, QueryRangesAndLimits) {
  auto o = options("history_query");
  History h(o);
  for (int i = 0; i < 100; ++i) {
    Fix a = make_fix(i, "A"), b = make_fix(i, "B");
    a.t = b.t = i;
    h.push(a, 0);
    h.push(b, 1);
  }
  h.flush();
  auto r = h.query("A", 10, 20, 0);
  ASSERT_EQ(r.size(), 11u);
  for (size_t k = 0; k < r.size(); ++k) {
    EXPECT_EQ(r[k].fix.tag, "A");
    EXPECT_EQ(r[k].fix.t, 10.0 + double(k));
  }
  r = h.query("B", 10, 20, 5);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r.front().fix.t, 10.0);
  EXPECT_EQ(r.back().fix.t, 14.0);
  r = h.query("", 50, 51, 0);  // all tags, time order then insertion order
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].fix.tag, "A");
  EXPECT_EQ(r[1].fix.tag, "B");
  EXPECT_EQ(r[2].fix.t, 51.0);
  EXPECT_EQ(h.query("", -kInf, kInf, 7).size(), 7u);
  EXPECT_TRUE(h.query("A", 20, 10, 0).empty());
  EXPECT_TRUE(h.query("C", -kInf, kInf, 0).empty());
  EXPECT_TRUE(h.query("A", 99.5, kInf, 0).empty());
}

TEST(History, LatestPerTagSurvivesRestart) {
  auto o = options("history_latest");
  {
    History h(o);
    EXPECT_TRUE(h.latest().empty());
    for (int i = 0; i < 30; ++i) h.push(make_fix(i, "T" + std::to_string(i % 3)), i);
    Fix odd = make_fix(100, "");  // an empty tag is still a tag
    h.push(odd, -1);
    Fix tie = make_fix(29, "T2");  // same t as the last T2 fix, pushed later: it wins
    tie.n_meas = 99;
    h.push(tie, 7);
    h.flush();
  }
  History h(o);
  const auto latest = h.latest();
  ASSERT_EQ(latest.size(), 4u);
  EXPECT_EQ(latest[0].fix.tag, "");
  EXPECT_EQ(latest[1].fix.tag, "T0");
  EXPECT_EQ(latest[1].floor, 27);
  expect_same_fix(latest[1].fix, make_fix(27, "T0"));
  EXPECT_EQ(latest[2].floor, 28);
  EXPECT_EQ(latest[3].fix.tag, "T2");
  EXPECT_EQ(latest[3].fix.n_meas, 99);
  EXPECT_EQ(latest[3].floor, 7);
}

TEST(History, RetentionPrunesByStoredTime) {
  auto o = options("history_retention");
  std::atomic<double> now{1000.0};
  o.clock = [&] { return now.load(); };
  o.retention = 100.0;
  o.prune_interval = 10.0;
  History h(o);
  for (int i = 0; i < 50; ++i) h.push(make_fix(i), 0);
  h.flush();
  now = 1050.0;
  for (int i = 0; i < 10; ++i) h.push(make_fix(100 + i), 0);
  h.flush();
  EXPECT_EQ(h.counters().pruned, 0u);
  now = 1120.0;  // cut-off 1020: the 50 rows stored at 1000 go
  h.push(make_fix(200), 0);
  h.flush();
  EXPECT_EQ(h.counters().pruned, 50u);
  auto rows = h.query("", -kInf, kInf, 0);
  ASSERT_EQ(rows.size(), 11u);
  EXPECT_EQ(rows.front().stored, 1050.0);
  EXPECT_EQ(rows.back().stored, 1120.0);
  now = 1125.0;  // cut-off 1025 would keep everything anyway; then 1151 (> interval): the 1050 rows go
  h.flush();
  now = 1151.0;
  h.flush();
  EXPECT_EQ(h.counters().pruned, 60u);
  EXPECT_EQ(h.query("", -kInf, kInf, 0).size(), 1u);
}

TEST(History, FullQueueShedsAndCounts) {
  auto o = options("history_shed");
  o.max_queue = 10;
  o.flush_interval = 30.0;  // the writer waits: the queue fills
  o.batch_rows = 1000;
  History h(o);
  int accepted = 0;
  for (int i = 0; i < 100; ++i) accepted += h.push(make_fix(i), 0) ? 1 : 0;
  EXPECT_EQ(accepted, 10);
  auto c = h.counters();
  EXPECT_EQ(c.queued, 10u);
  EXPECT_EQ(c.shed, 90u);
  h.flush();
  c = h.counters();
  EXPECT_EQ(c.committed, 10u);
  EXPECT_EQ(c.batches, 1u);
  EXPECT_EQ(h.query("", -kInf, kInf, 0).size(), 10u);
}

TEST(History, BatchesAreBoundedAndTimed) {
  auto o = options("history_batches");
  o.batch_rows = 100;
  o.flush_interval = 0.05;
  History h(o);
  for (int i = 0; i < 1000; ++i) h.push(make_fix(i), 0);
  h.flush();
  auto c = h.counters();
  EXPECT_EQ(c.committed, 1000u);
  EXPECT_GE(c.batches, 10u);
  // Without flush(), a lone row is committed within about flush_interval.
  h.push(make_fix(5000), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (h.counters().committed < 1001 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(h.counters().committed, 1001u);
}

TEST(History, ConcurrentPushAndQuery) {
  auto o = options("history_concurrent");
  o.batch_rows = 256;
  History h(o);
  std::vector<std::thread> threads;
  for (int w = 0; w < 3; ++w)
    threads.emplace_back([&h, w] {
      for (int i = 0; i < 2000; ++i) h.push(make_fix(i, "W" + std::to_string(w)), w);
    });
  size_t seen = 0;
  for (int k = 0; k < 20; ++k)
    seen = std::max(seen, h.query("W1", -kInf, kInf, 0).size() + h.latest().size());
  for (auto& t : threads) t.join();
  h.flush();
  EXPECT_EQ(h.counters().committed, 6000u);
  EXPECT_EQ(h.query("W1", -kInf, kInf, 0).size(), 2000u);
  EXPECT_EQ(h.latest().size(), 3u);
}

TEST(History, OpenErrorsNameThePath) {
  const auto dir = test::scratch_dir("history_errors");
  std::ofstream(dir / "plain-file") << "x";
  HistoryOptions o;
  o.path = dir / "plain-file" / "history.db";  // the parent is a file: cannot be created
  try {
    History h(o);
    ADD_FAILURE() << "opened " << o.path;
  } catch (const HistoryError& e) {
    EXPECT_NE(std::string(e.what()).find(o.path.string()), std::string::npos) << e.what();
  }
  o.path = dir / "garbage.db";
  {
    std::ofstream out(o.path, std::ios::binary);
    for (int i = 0; i < 512; ++i) out << "this is not an SQLite database ";
  }
  try {
    History h(o);
    ADD_FAILURE() << "opened " << o.path;
  } catch (const HistoryError& e) {
    EXPECT_NE(std::string(e.what()).find(o.path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a database"), std::string::npos) << e.what();
  }
  o.path = dir / "future.db";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(o.path.c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "PRAGMA user_version=99", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  EXPECT_THROW(History h(o), HistoryError);
  o.path = dir / "ok.db";
  o.batch_rows = 0;
  EXPECT_THROW(History h(o), HistoryError);
}

TEST(History, FailingWritesAreCountedNotFatal) {
  auto o = options("history_full");
  o.max_bytes = 96 * 1024;  // a few hundred rows fit, then SQLITE_FULL
  o.batch_rows = 200;
  History h(o);
  Fix bad = make_fix(1);
  bad.anchors = {"A|B"};
  EXPECT_FALSE(h.push(bad, 0));
  for (int i = 0; i < 3000; ++i) h.push(make_fix(i), 0);
  h.flush();
  const auto c = h.counters();
  EXPECT_EQ(c.invalid, 1u);
  EXPECT_GT(c.committed, 0u);
  EXPECT_GT(c.errors, 0u);
  EXPECT_EQ(c.committed + c.failed, 3000u);
  EXPECT_NE(c.last_error.find(o.path.string()), std::string::npos) << c.last_error;
  EXPECT_NE(c.last_error.find("full"), std::string::npos) << c.last_error;
  EXPECT_EQ(h.query("", -kInf, kInf, 0).size(), c.committed);  // what was committed stays readable
}

// Kill -9 of a writing process: every fix flushed before the kill is there and the file is intact.
TEST(History, SigkillLosesNothingFlushed) {
  auto o = options("history_crash");
  o.batch_rows = 256;
  o.flush_interval = 0.005;
  o.max_queue = 20000;
  const int flushed = 3000;
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // the child never returns into the test framework: it is killed, or alarm() ends it
    ::close(fds[0]);
    ::alarm(20);
    History h(o);
    for (int i = 0; i < flushed; ++i) h.push(make_fix(i), 1);
    h.flush();
    if (::write(fds[1], "flushed\n", 8) != 8) ::_exit(3);
    for (int i = flushed;; ++i) {
      h.push(make_fix(i), 2);
      if (i % 128 == 0) ::usleep(200);  // keep transactions in flight when the kill lands
    }
  }
  ::close(fds[1]);
  char buf[8] = {};
  size_t got = 0;
  while (got < sizeof buf) {
    const ssize_t n = ::read(fds[0], buf + got, sizeof buf - got);
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  ::close(fds[0]);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_EQ(std::string(buf, got), "flushed\n");
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child status " << status;

  EXPECT_EQ(integrity(o.path), "ok");
  History h(o);
  const auto rows = h.query("", -kInf, kInf, 0);
  ASSERT_GT(rows.size(), size_t(flushed));  // rows committed after the flush survive too
  for (int i = 0; i < flushed; ++i) {
    SCOPED_TRACE(i);
    expect_same_fix(rows[i].fix, make_fix(i));
    ASSERT_EQ(rows[i].floor, 1);
  }
  EXPECT_EQ(integrity(o.path), "ok");
}

// A writer that cannot keep up (here: every batch takes 0.1 s) must not fall further and further
// behind: rows are shed and counted once the oldest waiting one is max_lag old, so what a kill -9 can
// lose stays bounded in time at any rate.
TEST(History, AWriterThatFallsBehindShedsInsteadOfLagging) {
  auto o = options("history_lag");
  o.flush_interval = 0.01;
  o.max_lag = 0.05;
  o.clock = [] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return 1000.0;
  };
  History h(o);
  int pushed = 0, accepted = 0;
  double worst_lag = 0.0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(800);
  while (std::chrono::steady_clock::now() < until && pushed < 200'000) {
    accepted += h.push(make_fix(pushed++), 0) ? 1 : 0;
    if (pushed % 100 == 0) worst_lag = std::max(worst_lag, h.counters().lag);
    std::this_thread::sleep_for(std::chrono::microseconds(20));
  }
  h.flush();
  const auto c = h.counters();
  EXPECT_GT(c.shed_lag, 0u);
  EXPECT_EQ(c.shed, c.shed_lag);
  EXPECT_EQ(c.queued, static_cast<uint64_t>(accepted));
  EXPECT_EQ(c.queued + c.shed, static_cast<uint64_t>(pushed));
  EXPECT_EQ(c.committed, c.queued);
  EXPECT_EQ(c.pending, 0u);
  EXPECT_LT(worst_lag, 0.05 + 0.45) << "lag bounded by max_lag plus about one batch";
}

}  // namespace
}  // namespace rtls::serve
