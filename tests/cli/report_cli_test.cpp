// rtls report: PNGs and an HTML page from a simulated run, several estimates side by side; a missing
// gnuplot gives a clear error.
#include <gtest/gtest.h>

#include "cli/cli_support.hpp"

namespace rtls::test {
namespace {

bool have_gnuplot() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }

std::filesystem::path simulated_run() {
  const auto d = scratch_dir("report-sim");
  EXPECT_EQ(run_rtls("simulate --scenario fire-rescue-env4 --out " + d.string(), "report-sim").exit_code, 0);
  for (const char* m : {"chan", "gn"})
    EXPECT_EQ(
        run_rtls("solve --anchors " + (d / "anchors.csv").string() + " --input " + (d / "tdoa.csv").string() +
                     " --method " + m + " --out " + (d / (std::string(m) + ".csv")).string(),
                 "report-solve")
            .exit_code,
        0);
  return d;
}

TEST(ReportCli, WritesImagesAndAPageForSeveralEstimates) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot not installed";
  const auto d = simulated_run();
  const auto out = d / "report";
  const auto r = run_rtls("report --estimate " + (d / "chan.csv").string() + " --estimate " +
                              (d / "gn.csv").string() + " --label chan --label gn --truth " +
                              (d / "truth.csv").string() + " --anchors " + (d / "anchors.csv").string() +
                              " --scenario " + (d / "scenario.yaml").string() + " --out " + out.string(),
                          "report");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"trajectory.png", "height.png", "cdf.png", "axis_error.png"}) {
    ASSERT_TRUE(std::filesystem::exists(out / f)) << f;
    EXPECT_EQ(slurp(out / f).substr(1, 3), "PNG") << f;
    EXPECT_GT(std::filesystem::file_size(out / f), 5000u) << f;
  }
  const std::string html = slurp(out / "report.html");
  for (const char* s :
       {"<img src=\"trajectory.png\"", "<img src=\"height.png\"", ">chan</td>", ">gn</td>", "rmse_3d"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  // The site's floors are marked in the height plot (the top one at 1.8 m).
  const std::string gp = slurp(out / "plots.gp");
  EXPECT_NE(gp.find("first 1.8 nohead"), std::string::npos);
  EXPECT_NE(r.out.find("chan"), std::string::npos);

  // --dims 2 as in rtls eval: scored in 2-D, no 3-D RMSE in the table.
  const auto out2 = d / "report2d";
  const auto r2 = run_rtls("report --estimate " + (d / "gn.csv").string() + " --truth " +
                               (d / "truth.csv").string() + " --dims 2 --out " + out2.string(),
                           "report-2d");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const std::string html2 = slurp(out2 / "report.html");
  EXPECT_NE(html2.find("Scored in 2-D"), std::string::npos) << html2;
  EXPECT_NE(html2.find("<td>2</td>"), std::string::npos);
  EXPECT_NE(html2.find("&ndash;"), std::string::npos) << "no rmse_3d in 2-D";
}

TEST(ReportCli, MissingGnuplotIsAClearError) {
  const auto d = scratch_dir("report-nognuplot");
  const auto truth = write_file("report_truth.csv", "t,x,y,z\n0,0,0,0\n0.4,0.4,0,0\n0.8,0.8,0,0\n");
  const auto est = write_file("report_est.csv", "t,x,y,z\n0.5,0.6,0,0\n");
  // run_rtls has no environment hook: a shell assignment points RTLS_GNUPLOT at nothing.
  const std::string cmd = "RTLS_GNUPLOT=/nonexistent/gnuplot " + (binary_dir() / "bin" / "rtls").string() +
                          " report --estimate " + est.string() + " --truth " + truth.string() + " --out " +
                          d.string() + " 2>" + (d / "err.txt").string();
  const int status = std::system(cmd.c_str());
  EXPECT_NE(status, 0);
  EXPECT_NE(slurp(d / "err.txt").find("gnuplot not found"), std::string::npos) << slurp(d / "err.txt");
}

TEST(ReportCli, EstimatesOutsideTheTruthSpanFail) {
  const auto truth = write_file("report_truth2.csv", "t,x,y,z\n0,0,0,0\n1,1,0,0\n");
  const auto est = write_file("report_est2.csv", "t,x,y,z\n5,0.6,0,0\n");
  const auto r = run_rtls("report --estimate " + est.string() + " --truth " + truth.string() + " --out " +
                              scratch_dir("report-nomatch").string(),
                          "report-nomatch");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no estimate matched the truth"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rtls::test
