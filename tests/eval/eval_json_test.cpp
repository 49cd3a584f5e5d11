#include "rtls/io/eval_json.hpp"

#include <gtest/gtest.h>

namespace rtls::io {
namespace {

TEST(EvalJson, KeysPooledAndPerTag) {
  std::vector<eval::MatchedPoint> pts{{0.0, "a", Vec3(0.3, 0.4, 0.0), Vec3::Zero()},
                                      {1.0, "b", Vec3(0.0, 0.0, 2.0), Vec3::Zero()}};
  eval::EvalReport r = eval::score(pts, 3);
  r.counts.gap = 2;
  const nlohmann::json j = eval_to_json(r);
  for (const char* key :
       {"n", "rmse_2d", "rmse_3d", "mean_3d", "median_3d", "p90_3d", "p95_3d", "max_3d", "mrse"}) {
    EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j["tags"]["a"].contains(key)) << key;
  }
  EXPECT_EQ(j["n"], 2);
  EXPECT_EQ(j["dims"], 3);
  EXPECT_EQ(j["skipped"]["gap"], 2);
  EXPECT_DOUBLE_EQ(j["max_3d"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["tags"]["a"]["rmse_2d"].get<double>(), 0.5);
  EXPECT_EQ(j["tags"]["b"]["n"], 1);
}

TEST(EvalJson, EmptyGivesNulls) {
  const nlohmann::json j = eval_to_json(eval::score({}, 3));
  EXPECT_EQ(j["n"], 0);
  EXPECT_TRUE(j["rmse_3d"].is_null() || j.dump().find("null") != std::string::npos);
  EXPECT_NE(j.dump().find("\"rmse_3d\":null"), std::string::npos);
  EXPECT_TRUE(j["tags"].is_object());
  EXPECT_TRUE(j["tags"].empty());
}

TEST(EvalJson, AlignedHasTransform) {
  std::vector<eval::MatchedPoint> pts;
  for (int i = 0; i < 5; ++i) pts.push_back({0.0, "", Vec3(i, i * i, 1.0), Vec3(i, i * i, 0.0)});
  const auto aligned = eval::evaluate_aligned(pts, eval::AlignMode::kYaw, 3);
  ASSERT_TRUE(aligned);
  const nlohmann::json j = aligned_to_json(*aligned);
  EXPECT_NEAR(j["transform"]["translation"][2].get<double>(), -1.0, 1e-12);
  EXPECT_NEAR(j["transform"]["yaw_deg"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j["rmse_3d"].get<double>(), 0.0, 1e-9);
}

}  // namespace
}  // namespace rtls::io
