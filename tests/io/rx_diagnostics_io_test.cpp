// diagnostics.csv: round trip, optional columns, bad rows.
#include "rtls/io/rx_diagnostics_io.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace rtls::io {
namespace {

TEST(RxDiagnosticsIo, RoundTripIsExact) {
  std::vector<RxDiagnostics> rows(2);
  rows[0] = {0.1, "T", "A1", -91.644116, -87.297953, 2229, 2343, 2238, 321, 123, 8, 1, 0.0};
  rows[1] = {0.2, "T", "A2", -95.1, -84.3, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, -1, kNaN};
  std::stringstream s;
  write_rx_diagnostics(s, rows);
  Diagnostics diag;
  CsvReader reader(s, "d.csv", diag);
  const auto back = read_rx_diagnostics(reader);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].fp_power, -91.644116);
  EXPECT_EQ(back[0].cir_power, 321);
  EXPECT_EQ(back[0].los, 1);
  EXPECT_EQ(back[1].los, -1);
  EXPECT_TRUE(std::isnan(back[1].fp_ampl1));
  EXPECT_TRUE(diag.empty());
}

TEST(RxDiagnosticsIo, BadRowsAreReportedAndSkipped) {
  std::stringstream s(
      "t,tag,anchor,fp_power,rx_power,los\n"
      "0.1,T,A,-90,-86,1\n"
      "0.2,T,A,x,-86,1\n"
      "0.3,T,A,-90,-86,2\n"
      "0.05,T,A,-90,-86,0\n"
      "0.4,T,A,-90,-86,\n");
  Diagnostics diag;
  CsvReader reader(s, "d.csv", diag);
  const auto rows = read_rx_diagnostics(reader);
  EXPECT_EQ(rows.size(), 2u);
  EXPECT_EQ(diag.count(IssueKind::kMalformed), 1);
  EXPECT_EQ(diag.count(IssueKind::kInvalidValue), 1);
  EXPECT_EQ(diag.count(IssueKind::kTimeBackwards), 1);
}

}  // namespace
}  // namespace rtls::io
