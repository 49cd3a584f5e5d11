// Tags that are heard but never solved: the list and its order, and in the real server a tag with
// too few ranges is named in /api/health `unsolved` with the stage and reason until it gets a fix.
#include "rtls/serve/unsolved_tags.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "rtls/serve/server.hpp"
#include "serve/lab_site.hpp"
#include "support/http_test_client.hpp"

namespace rtls::serve {
namespace {

using nlohmann::json;

TEST(UnsolvedTags, CountsUntilTheNextFixAndListsTheWorstFirst) {
  UnsolvedTags u(3);
  u.on_unsolved("B", 1.0, "solve_failed", "too_few_measurements", 2, 100.0);
  u.on_unsolved("B", 2.0, "rejected", "residual above max_residual", 5, 101.0);
  u.on_unsolved("A", 2.0, "waiting", "", 4, 101.0);
  u.on_unsolved("C", 2.0, "waiting", "", 4, 101.0);
  u.on_unsolved("D", 2.0, "waiting", "", 4, 101.0);  // beyond the cap of 3
  EXPECT_EQ(u.size(), 3u);
  EXPECT_EQ(u.dropped(), 1u);
  const auto w = u.worst(10);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].id, "B");
  EXPECT_EQ(w[0].epochs, 2u);
  EXPECT_EQ(w[0].stage, "rejected");  // the latest epoch's
  EXPECT_EQ(w[0].reason, "residual above max_residual");
  EXPECT_EQ(w[0].measurements, 5);
  EXPECT_DOUBLE_EQ(w[0].last_seen, 101.0);
  EXPECT_EQ(w[1].id, "A");  // ties by id
  EXPECT_EQ(w[2].id, "C");
  EXPECT_EQ(u.worst(1).size(), 1u);
  u.clear("B");
  u.clear("nobody");
  EXPECT_EQ(u.size(), 2u);
  EXPECT_EQ(u.worst(10)[0].id, "A");
}

TEST(ServerUnsolved, ATagWithTooFewRangesIsNamedUntilItsFirstFix) {
  ServerConfig c = test::lab_config(1);
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();
  Epoch two = test::lab_epoch("U", 1.0, {3, 4, 1});
  two.ranges.resize(2);  // two anchors in range: nothing to solve in 3-D
  const AnchorSet a = test::lab_box();
  for (double t : {1.0, 2.0, 3.0}) {
    two.t = t;
    ASSERT_EQ(test::http_request(port, "POST", "/api/ingest", encode_json(two, true, a) + "\n").status, 200);
  }
  server.drain();
  json h = json::parse(test::http_get(port, "/api/health").body);
  ASSERT_EQ(h["unsolved"]["count"], 1) << h["unsolved"].dump();
  const json& u = h["unsolved"]["tags"][0];
  EXPECT_EQ(u["id"], "U");
  EXPECT_EQ(u["epochs"], 3);
  EXPECT_EQ(u["stage"], "solve_failed");
  EXPECT_EQ(u["measurements"], 2);
  EXPECT_FALSE(u["reason"].get<std::string>().empty());
  EXPECT_DOUBLE_EQ(u["t"].get<double>(), 3.0);
  // A full epoch solves it, and it leaves the list.
  ASSERT_EQ(test::http_request(port, "POST", "/api/ingest", test::lab_line("U", 4.0, {3, 4, 1})).status, 200);
  server.drain();
  h = json::parse(test::http_get(port, "/api/health").body);
  EXPECT_EQ(h["unsolved"]["count"], 0) << h["unsolved"].dump();
  server.stop();
}

}  // namespace
}  // namespace rtls::serve
