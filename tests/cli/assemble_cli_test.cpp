// `rtls assemble` with wireless sync on a simulated raw arrival log written in the documented format.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "cli/cli_support.hpp"
#include "rtls/core/anchor.hpp"
#include "rtls/ranging/arrival_sim.hpp"

namespace rtls::test {
namespace {

TEST(AssembleCli, WirelessSyncLogGivesCentimetreTdoaAndReportsSyncHealth) {
  const AnchorSet anchors({{"R", Vec3(0, 0, 3), 0.0},
                           {"B", Vec3(12, 0, 3), 0.0},
                           {"C", Vec3(12, 9, 3), 0.0},
                           {"D", Vec3(0, 9, 3), 0.0}});
  const Vec3 tag(4, 3, 1);
  ranging::ArrivalSimOptions o;
  o.duration = 5.0;
  o.seed = 12;
  const auto events = ranging::simulate_arrivals(anchors, ranging::random_clocks(4, 20e-6, 12), {&tag, 1}, o);
  std::string text = "kind,anchor,source,seq,rx,tx\n";
  for (const auto& e : events) {
    const bool sync = e.kind == ranging::RawArrival::Kind::kSync;
    text += fmt::format("{},{},{},{},{},{}\n", sync ? "sync" : "blink", anchors[e.anchor].id,
                        sync ? anchors[e.source].id : "T1", e.seq, e.rx, sync ? std::to_string(e.tx) : "");
  }
  text += "blink,R,T1,x,5,\n";  // one malformed row
  const auto log = write_file("asm_wireless.csv", text);
  const auto afile =
      write_file("asm_wireless_anchors.csv", "id,x,y,z\nR,0,0,3\nB,12,0,3\nC,12,9,3\nD,0,9,3\n");
  const auto r =
      run_rtls("assemble --arrivals " + log.string() + " --anchors " + afile.string() + " --reference R",
               "assemble-wireless");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(fmt::format(":{}: malformed", events.size() + 2)), std::string::npos) << r.err;
  for (const char* id : {"B", "C", "D"})
    EXPECT_NE(r.err.find(fmt::format("sync {}: usable", id)), std::string::npos) << r.err;
  // Check every difference against the geometry: 100 ps per stamp → ≈ 4.2 cm per difference.
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "t,tag,idA,idB,ddiff,sigma");
  double sq = 0;
  int n = 0;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string t, tg, a, b, d;
    std::getline(f, t, ',');
    std::getline(f, tg, ',');
    std::getline(f, a, ',');
    std::getline(f, b, ',');
    std::getline(f, d, ',');
    ASSERT_EQ(a, "R");
    const Vec3 pb = anchors.position(*anchors.find(b));
    const double truth = (tag - pb).norm() - (tag - anchors.position(0)).norm();
    sq += (std::stod(d) - truth) * (std::stod(d) - truth);
    ++n;
  }
  EXPECT_GT(n, 3 * 95);  // 100 blinks, the first ones before the sync has converged
  EXPECT_LT(std::sqrt(sq / n), 0.055);
}

}  // namespace
}  // namespace rtls::test
