// `rtls twr` (error model vs simulated exchanges, raw TWR logs → ranges) and `rtls assemble` through
// the real binary.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli/cli_support.hpp"

namespace rtls::test {
namespace {

nlohmann::json twr_json(const std::string& args, const std::string& name) {
  const auto r = run_rtls("twr " + args + " --json", name);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

TEST(TwrCli, AltDsSymmetricRepliesGiveHalfXiTimesReply) {
  const auto j = twr_json(
      "--method altds --distance 3 --reply-a 490e-6 --reply-b 490e-6 --drift-a 10 --drift-b -10 --xi 1 "
      "--trials 300",
      "twr-altds");
  // ½·1 ppm·490 µs = 0.245 ns = 7.345 cm.
  EXPECT_NEAR(j["analytic_error_m"].get<double>(), 0.07345, 0.0002);
  EXPECT_NEAR(j["sim_mean_error_m"].get<double>(), j["analytic_error_m"].get<double>(), 0.002);
  EXPECT_LT(j["sim_std_error_m"].get<double>(), 0.005);  // tick rounding only
  EXPECT_EQ(j["trials"], 300);
  EXPECT_EQ(j["method"], "altds");
}

TEST(TwrCli, SdsWithUnequalRepliesAndSsWithDrift) {
  const auto sds = twr_json(
      "--method sds --distance 5.494 --reply-a 4.64e-3 --reply-b 0.4e-3 --drift-a 20 --drift-b -20 --trials "
      "100",
      "twr-sds");
  EXPECT_NEAR(sds["analytic_error_m"].get<double>(), -42.40e-9 * 299792458.0, 0.01);  // R3: −12.7 m
  EXPECT_NEAR(sds["sim_mean_error_m"].get<double>(), sds["analytic_error_m"].get<double>(), 0.005);
  const auto ss = twr_json(
      "--method ss --distance 5 --reply-a 0 --reply-b 1e-3 --drift-a 2 --drift-b 0 --trials 50 "
      "--timestamp-noise 1e-10 --seed 4",
      "twr-ss");
  EXPECT_NEAR(ss["analytic_error_m"].get<double>(), 0.5 * 2e-6 * 1e-3 * 299792458.0, 0.001);  // ≈ 0.30 m
  EXPECT_NEAR(ss["sim_mean_error_m"].get<double>(), ss["analytic_error_m"].get<double>(), 0.015);
  EXPECT_GT(ss["sim_std_error_m"].get<double>(), 0.02);  // 100 ps stamps ≈ 3 cm
  EXPECT_LT(ss["sim_std_error_m"].get<double>(), 0.045);
}

TEST(TwrCli, TextOutputAndBadArguments) {
  const auto r = run_rtls(
      "twr --method ads --distance 2 --reply-a 0 --reply-b 400e-6 --drift-a 10 --drift-b -10", "twr-text");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("analytic ToF error"), std::string::npos);
  EXPECT_NE(r.out.find("simulated, 1000 exchanges"), std::string::npos);
  const auto bad =
      run_rtls("twr --method xx --distance 2 --reply-a 0 --reply-b 1 --drift-a 0 --drift-b 0", "twr-bad");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--method must be"), std::string::npos);
  const auto missing = run_rtls("twr --method ss --distance 2", "twr-missing");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("--reply-a is required"), std::string::npos);
}

TEST(TwrCli, LogModeWritesRangesAndReportsBadRows) {
  const auto anchors = write_file("twr_anchors.csv", "id,x,y,z,delay\nA0,0,0,0,0\nA1,5,0,0,0\n");
  // 100/300-tick exchanges: ToF = 100 ticks = 1.565 ns → 0.4692 m (vacuum c).
  const auto log = write_file("twr_log.csv",
                              "t,tag,anchor,poll_tx,poll_rx,resp_tx,resp_rx,final_tx,final_rx\n"
                              "0.1,T,A0,100,200,300,400,500,600\n"
                              "0.2,T,A1,100,200,300,4x0,500,600\n"
                              "0.3,T,A1,1099511627700,200,300,224,324,600\n");
  const auto out = binary_dir() / "test-scratch" / "files" / "twr_ranges.csv";
  const auto r = run_rtls(
      "twr --log " + log.string() + " --anchors " + anchors.string() + " --out " + out.string(), "twr-log");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("twr_log.csv:3: malformed"), std::string::npos) << r.err;
  const std::string text = slurp(out);
  EXPECT_EQ(text.rfind("t,tag,anchor,range,sigma\n", 0), 0u) << text;
  EXPECT_NE(text.find("0.1,T,A0,0.46917"), std::string::npos) << text;
  EXPECT_NE(text.find("0.3,T,A1,0.46917"), std::string::npos) << text;  // poll_tx just before the wrap
}

TEST(AssembleCli, ArrivalLogBecomesTdoaRows) {
  // Wired mode: one common clock; the tag at (1, 1) between four anchors on a 4 m square.
  const auto anchors = write_file("asm_anchors.csv", "id,x,y,z\nR,0,0,0\nB,4,0,0\nC,4,4,0\nD,0,4,0\n");
  // Arrival ticks: t0 + |p − a|/c in ticks (|p − R| = √2, |p − B| = |p − D| = √10, |p − C| = √18).
  const auto ticks = [](double metres) {
    return static_cast<long long>(1000000 + metres / 299792458.0 * 63.8976e9 + 0.5);
  };
  std::string text = "kind,anchor,source,seq,rx,tx\n";
  for (const auto& [id, d] :
       {std::pair{"R", 1.41421356}, {"B", 3.16227766}, {"C", 4.24264069}, {"D", 3.16227766}})
    text += std::string("blink,") + id + ",tag1,1," + std::to_string(ticks(d)) + ",\n";
  text += "blink,B,tag1,1,12345,\n";  // duplicate of B
  const auto log = write_file("asm_log.csv", text);
  const auto r = run_rtls("assemble --arrivals " + log.string() + " --anchors " + anchors.string() +
                              " --reference R --sync wired --no-geometry-gate",
                          "assemble");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("t,tag,idA,idB,ddiff,sigma\n", 0), 0u) << r.out;
  EXPECT_NE(r.out.find(",tag1,R,B,1.75"), std::string::npos) << r.out;  // √10 − √2 = 1.748, ticks of 4.7 mm
  EXPECT_NE(r.out.find(",tag1,R,C,2.82"), std::string::npos) << r.out;  // √18 − √2 = 2.828
  EXPECT_NE(r.out.find(",tag1,R,D,1.75"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("1 duplicates"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 blinks, 3 TDOAs"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rtls::test
