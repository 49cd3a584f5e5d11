// `rtls crlb`, `rtls bench solve` and `rtls demo` through the real binary.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli/cli_support.hpp"

namespace rtls::test {
namespace {

const char* kFireRescue = "id,x,y,z\n1,0,0,2.85\n2,0,4,0.5\n3,4,4,0.5\n4,4,0,0.5\n";

TEST(CrlbCli, TdoaAtTheFireRescueTestPointsMatchesTheReferenceValues) {
  const auto anchors = write_file("fr_anchors.csv", kFireRescue);
  const auto points =
      write_file("fr_points.csv", "x,y,z\n1.5,1.4,0.8\n2.6,2.8,1.2\n1.9,2.1,1.6\n1.3,1.7,1.8\n");
  for (const char* ref : {"1", "3"}) {  // the correct bound does not depend on the reference
    const auto r = run_rtls("crlb --anchors " + anchors.string() + " --points " + points.string() +
                                " --measurement tdoa --sigma 0.01 --json --ref " + ref,
                            std::string("crlb-") + ref);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["points"].size(), 4u);
    const double expected[4] = {3.316, 3.046, 3.000, 3.228};  // per unit sigma (TC-10)
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(j["points"][i]["crlb_rms"].get<double>(), 0.01 * expected[i], 0.01 * 0.0006) << i;
      EXPECT_NEAR(j["points"][i]["gdop"].get<double>(), expected[i], 0.0006);
    }
  }
}

TEST(CrlbCli, GridCoversTheRequestedPointsAndDegeneratePointsAreNull) {
  const auto anchors = write_file("plane.csv", "id,x,y,z\nA,0,0,0\nB,4,0,0\nC,4,4,0\nD,0,4,0\n");
  const auto r = run_rtls(
      "crlb --anchors " + anchors.string() + " --grid 0:4:2,0:4:2,0:1:1 --measurement toa --sigma 0.1 --json",
      "crlb-grid");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["points"].size(), 18u);  // 3 × 3 × 2
  int null_points = 0;
  for (const auto& p : j["points"]) {
    if (p["crlb_rms"].is_null()) {
      ++null_points;
      EXPECT_EQ(p["z"].get<double>(), 0.0);  // in the anchor plane z is unobservable
    }
  }
  EXPECT_EQ(null_points, 9);
}

TEST(BenchCli, SolvePrintsTheDocumentedJson) {
  const auto r = run_rtls("bench solve --method gn --anchors 8 --n 200 --json", "bench");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "gn");
  EXPECT_EQ(j["anchors"], 8);
  EXPECT_GT(j["fixes_per_s"].get<double>(), 0.0);
  EXPECT_EQ(j["failures"], 0);
  EXPECT_LT(j["rmse_3d"].get<double>(), 0.2);  // 5 cm ranges, 8 anchors
}

TEST(DemoCli, FireRescueSummaryReportsEveryTestPointNearTheCrlb) {
  const auto r = run_rtls("demo --seed 3 --blinks 200", "demo");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* p :
       {"(1.50, 1.40, 0.80)", "(2.60, 2.80, 1.20)", "(1.90, 2.10, 1.60)", "(1.30, 1.70, 1.80)"})
    EXPECT_NE(r.out.find(p), std::string::npos) << p;
  // "gn RMSE 0.0xxx m (r.rrx CRLB)": the ratio must be close to 1 with 200 blinks per point.
  const auto pos = r.out.find("gn RMSE");
  ASSERT_NE(pos, std::string::npos) << r.out;
  const auto open = r.out.find('(', pos);
  const double ratio = std::stod(r.out.substr(open + 1));
  EXPECT_GT(ratio, 0.85);
  EXPECT_LT(ratio, 1.15);
  EXPECT_EQ(r.out.find("could not be solved"), std::string::npos);
}

}  // namespace
}  // namespace rtls::test
