// `rtls serve` with a hostile or damaged history file, end to end: the real binary, real sockets on
// 127.0.0.1, raw bytes where a client library would clean them up. Each test is a regression test of one
// finding of the security review: it failed (a leaked file, a crash, a 500, a frozen tag, a spinning accept
// loop) before the server was hardened.
#include <gtest/gtest.h>

#include "cli/serve_security_support.hpp"

namespace rtls::test {
namespace {

using namespace rtls::test::security;

// ---------------------------------------------------------------------------------------------------
// 4. and 5. The history: a row no ingest accepts today, corrupt pages

std::string history_config(const std::filesystem::path& db) {
  return site_config("", "history: {path: \"" + db.string() + "\"}\n");
}

TEST(ServeSecurity, HistoryRowWithANonUtf8TagIsSkippedAtRestore) {
  const auto dir = scratch_dir("serve-security-history-utf8");
  const auto db = dir / "h.db";
  const std::string cfg = config_file("history-utf8", history_config(db));
  {
    auto first = start(cfg);
    ASSERT_NE(first->port(), 0) << first->output();
    ASSERT_EQ(post_lines(first->port(), epoch_line("T1", 1000.0)).status, 200);
    ASSERT_TRUE(
        health_when(first->port(), [](const json& j) { return counter(j, "history", "committed") >= 1; }));
    ASSERT_EQ(first->terminate(), 0);
  }
  const std::string now = num(std::floor(static_cast<double>(std::time(nullptr))));
  const std::string out =
      sqlite(db,
             "INSERT INTO fixes(tag, t, x, y, z, cov_xx, cov_xy, cov_xz, cov_yy, cov_yz, cov_zz, "
             "floor, method, flags, n_meas, residual, iterations, anchors, stored) VALUES "
             "(CAST(X'54FFFE' AS TEXT), 1001, 1, 2, 3, 0.01, 0, 0, 0.01, 0, 0.01, -1, 'gn', 0, 5, "
             "0.01, 3, 'A0|A1|A2|A3|A4', " +
                 now + ");\nSELECT count(*) FROM fixes WHERE tag = CAST(X'54FFFE' AS TEXT);\n",
             "history-utf8");
  ASSERT_EQ(out, "1\n") << "sqlite3: " << out;

  auto server = start(cfg);
  ASSERT_NE(server->port(), 0) << server->output();
  int status = 0;
  const auto h = get_json(server->port(), "/api/health", &status);
  EXPECT_EQ(status, 200) << "the first GET /api/health after restoring the bad row";
  EXPECT_EQ(counter(h, "history", "restore_skipped"), 1);
  const HttpResult tags = get(server->port(), "/api/tags");
  EXPECT_EQ(tags.status, 200);
  const json t = json::parse(tags.body, nullptr, false);
  ASSERT_TRUE(t.is_array()) << tags.body;
  ASSERT_EQ(t.size(), 1u) << tags.body;
  EXPECT_EQ(t[0]["id"], "T1");
  EXPECT_EQ(get(server->port(), "/api/history?limit=100000").status, 200);
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

TEST(ServeSecurity, CorruptHistoryPagesAnswer503AndTheServerGoesOn) {
  const auto dir = scratch_dir("serve-security-history-corrupt");
  const auto db = dir / "h.db";
  const std::string cfg = config_file("history-corrupt", history_config(db));
  constexpr int kFixes = 21000;
  {
    auto first = start(cfg);
    ASSERT_NE(first->port(), 0) << first->output();
    std::string body;
    for (int i = 0; i < kFixes; ++i) {
      body += epoch_line("T1", 1000.0 + 0.25 * i) + "\n";
      if (body.size() > 800000 || i + 1 == kFixes) {
        const HttpResult r = post_lines(first->port(), body);
        ASSERT_EQ(r.status, 200) << r.body;
        body.clear();
      }
    }
    const auto h = health_when(
        first->port(), [](const json& j) { return counter(j, "history", "committed") >= 20000; }, 30000ms);
    ASSERT_GE(counter(h, "history", "committed"), 20000) << (h ? h->dump() : "");
    ASSERT_EQ(first->terminate(), 0);
  }
  // Everything in the main file, then the table's leaf pages (a full scan reads every one of them).
  sqlite(db, "PRAGMA wal_checkpoint(TRUNCATE);\n", "checkpoint");
  const int page_size = std::atoi(sqlite(db, "PRAGMA page_size;\n", "page-size").c_str());
  ASSERT_GE(page_size, 512);
  std::vector<long> leaves;
  {
    const std::string list =
        sqlite(db, "SELECT pageno FROM dbstat WHERE name = 'fixes' AND pagetype = 'leaf' ORDER BY pageno;\n",
               "leaves");
    size_t pos = 0;
    while (pos < list.size()) {
      const size_t eol = list.find('\n', pos);
      const long p = std::atol(list.substr(pos, eol - pos).c_str());
      if (p > 0) leaves.push_back(p);
      if (eol == std::string::npos) break;
      pos = eol + 1;
    }
  }
  ASSERT_GE(leaves.size(), 40u) << "the table should span many pages";
  {
    std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
    ASSERT_TRUE(f);
    const std::string garbage(static_cast<size_t>(page_size), '\xff');
    for (size_t k = leaves.size() / 2 - 4; k < leaves.size() / 2 + 4; ++k) {
      f.seekp(static_cast<std::streamoff>(leaves[k] - 1) * page_size);
      f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
    }
    ASSERT_TRUE(f);
  }

  auto server = start(cfg);
  ASSERT_NE(server->port(), 0) << "the server did not start on the damaged history\n" << server->output();
  // limit: the largest the API takes (100 000, docs/server.md) is far above the 21 000 rows: a full scan
  const HttpResult all = get(server->port(), "/api/history?limit=100000");
  EXPECT_EQ(all.status, 503) << all.body.substr(0, 300);
  EXPECT_FALSE(json::parse(all.body, nullptr, false).is_discarded()) << all.body.substr(0, 300);
  ASSERT_TRUE(server->alive()) << server->output();
  const HttpResult one = get(server->port(), "/api/history?tag=T1&limit=100000");
  EXPECT_EQ(one.status, 503) << one.body.substr(0, 300);
  int status = 0;
  const auto h = get_json(server->port(), "/api/health", &status);
  EXPECT_EQ(status, 200);
  EXPECT_GE(counter(h, "history", "api_errors"), 1);
  // and it goes on working: new fixes come in and are served
  EXPECT_EQ(post_lines(server->port(), epoch_line("T2", 9000.0)).status, 200);
  EXPECT_TRUE(wait_until([&] { return get(server->port(), "/api/tags/T2").status == 200; }, 5000ms));
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

TEST(ServeSecurity, RestoredTagsAreEvictedAfterTagTimeoutToo) {
  const auto dir = scratch_dir("serve-security-evict-restored");
  const std::string cfg = config_file(
      "evict-restored",
      site_config("", "ingest: {tag_timeout: 1}\nhistory: {path: \"" + (dir / "h.db").string() + "\"}\n"));
  {
    auto first = start(cfg);
    ASSERT_NE(first->port(), 0) << first->output();
    ASSERT_EQ(post_lines(first->port(), epoch_line("R1", 1000.0)).status, 200);
    ASSERT_TRUE(
        health_when(first->port(), [](const json& j) { return counter(j, "history", "committed") >= 1; }));
    ASSERT_EQ(first->terminate(), 0);
  }
  auto server = start(cfg);
  ASSERT_NE(server->port(), 0) << server->output();
  const auto started = Clock::now();
  const auto t = get_json(server->port(), "/api/tags");
  ASSERT_TRUE(t);
  ASSERT_EQ(t->size(), 1u) << "R1 was not restored";
  size_t left = 1;
  const bool gone = wait_until(
      [&] {
        const auto now = get_json(server->port(), "/api/tags");
        left = now ? now->size() : 99;
        return left == 0;
      },
      std::chrono::duration_cast<std::chrono::milliseconds>(started + 3s - Clock::now()));
  EXPECT_TRUE(gone) << "the restored tag is still in /api/tags 3 s after start-up (tag_timeout 1 s)";
  EXPECT_EQ(server->terminate(), 0);
}

}  // namespace
}  // namespace rtls::test
