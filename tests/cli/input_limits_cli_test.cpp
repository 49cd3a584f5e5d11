// Hostile input files through the real binary: what reaches the terminal stays short and inert, and
// a byte order mark or CRLF line ends do not stop a read.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "cli/cli_support.hpp"

namespace rtls::test {
namespace {

const char* kAnchors = "id,x,y,z\nA,0,0,3\nB,10,0,0.5\nC,10,8,3\nD,0,8,0.5\n";

// Exact ranges from (4, 3, 1.2) to the anchors above at time t, one line per anchor.
std::string epoch_rows(double t, const std::string& line_end = "\n") {
  const double a[4][3] = {{0, 0, 3}, {10, 0, 0.5}, {10, 8, 3}, {0, 8, 0.5}};
  std::ostringstream s;
  s.precision(12);
  for (int i = 0; i < 4; ++i) {
    const double dx = 4 - a[i][0], dy = 3 - a[i][1], dz = 1.2 - a[i][2];
    s << t << ",T1,"
      << "ABCD"[i] << "," << std::sqrt(dx * dx + dy * dy + dz * dz) << line_end;
  }
  return s.str();
}

bool has_raw_escape(const std::string& text) { return text.find('\x1b') != std::string::npos; }

int rows_of(const std::string& out) {
  int n = 0;
  for (char c : out) n += c == '\n';
  return n - 1;  // the header
}

TEST(InputLimitsCli, HugeSingleLineHeaderIsAShortFatalError) {
  const auto anchors = write_file("limits_anchors.csv", kAnchors);
  const auto big = write_file("limits_big_header.csv", std::string(8 << 20, 'h') + "\x1b[2J,t\n1,2\n");
  const auto r = run_rtls("solve --anchors " + anchors.string() + " --input " + big.string() + " --method gn",
                          "limits-header");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_LT(r.err.size(), 1000u) << r.err.substr(0, 1000);
  EXPECT_NE(r.err.find(big.string() + ":1: missing column: the header line is"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("limit of 65536 bytes"), std::string::npos) << r.err;
}

TEST(InputLimitsCli, OverLongLineIsSkippedAndCountedAndTheRestIsSolved) {
  const auto anchors = write_file("limits_anchors.csv", kAnchors);
  const std::string text = "t,tag,anchor,range\n" + epoch_rows(0.0) + "0.05,T1,A," +
                           std::string(1 << 20, '7') + "\n" + epoch_rows(0.1);
  const auto input = write_file("limits_long_line.csv", text);
  const auto r =
      run_rtls("solve --anchors " + anchors.string() + " --input " + input.string() + " --method gn",
               "limits-long-line");
  ASSERT_EQ(r.exit_code, 0) << r.err.substr(0, 2000);
  EXPECT_EQ(rows_of(r.out), 2) << r.out;
  EXPECT_NE(r.err.find(input.string() + ":6: line too long: line is 1048586 bytes"), std::string::npos)
      << r.err.substr(0, 2000);
  EXPECT_NE(r.err.find("skipped 1 record: 1 line too long"), std::string::npos) << r.err.substr(0, 2000);
  EXPECT_LT(r.err.size(), 1000u);
}

TEST(InputLimitsCli, ControlBytesInBadLinesAreEscapedOnTheTerminal) {
  const auto anchors = write_file("limits_anchors.csv", kAnchors);
  const std::string text = "t,tag,anchor,range\n" + epoch_rows(0.0) + "0.05,T1,\x1b]0;owned\x07,3\n" +
                           "0.06,T1,A,\x1b[31m5\n" + epoch_rows(0.1);
  const auto input = write_file("limits_control.csv", text);
  const auto r =
      run_rtls("solve --anchors " + anchors.string() + " --input " + input.string() + " --method gn",
               "limits-control");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(rows_of(r.out), 2) << r.out;
  EXPECT_FALSE(has_raw_escape(r.err)) << r.err;
  EXPECT_NE(r.err.find("unknown anchor '\\x1b]0;owned\\x07'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'range' is not a number: '\\x1b[31m5'"), std::string::npos) << r.err;
}

TEST(InputLimitsCli, ByteOrderMarkAndCrlfFilesAreRead) {
  std::string anchors_text = "\xEF\xBB\xBF";
  for (const char* p = kAnchors; *p; ++p)
    anchors_text += *p == '\n' ? std::string("\r\n") : std::string(1, *p);
  const auto anchors = write_file("limits_bom_anchors.csv", anchors_text);
  const auto input =
      write_file("limits_bom_ranges.csv",
                 "\xEF\xBB\xBFt,tag,anchor,range\r\n" + epoch_rows(0.0, "\r\n") + epoch_rows(0.1, "\r\n"));
  const auto r = run_rtls(
      "solve --anchors " + anchors.string() + " --input " + input.string() + " --method gn", "limits-bom");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(rows_of(r.out), 2) << r.out;
  EXPECT_EQ(r.err.find("skipped"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rtls::test
