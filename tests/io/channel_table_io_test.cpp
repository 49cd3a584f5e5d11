// Channel tables: both namings, bad rows, the round trip of our naming.
#include "rtls/io/channel_table_io.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace rtls::io {
namespace {

using nlos::ChannelClass;

TEST(ChannelTableIo, ReadsTheBielefeldNamingAndIgnoresItsLevels) {
  std::stringstream s(
      "Dist,FP,FPAmp1,FPAmp2,FPAmp3,CIR,stdN,maxN,preamCnt,RSS_CIR,RSS_FP,powerDiff,Label\n"
      "5.36,47561,2229,2343,2238,321,8,230,123,0,0,99,1\n"
      "7.1,47000,600,700,650,150,10,220,121,-1,-2,-3,2\n");
  Diagnostics diag;
  CsvReader reader(s, "t.csv", diag);
  const auto rows = read_channel_table(reader);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(diag.empty());
  EXPECT_EQ(rows[0].reading.fp_ampl2, 2343);
  EXPECT_EQ(rows[0].label, ChannelClass::kLos);
  EXPECT_EQ(rows[1].label, ChannelClass::kNlos);
  EXPECT_EQ(rows[1].line, 3);
  EXPECT_NEAR(nlos::power_levels(rows[0].reading).diff(), 4.346163, 1e-6);  // recomputed, not 99
}

TEST(ChannelTableIo, BadRowsAreNamedCountedAndSkipped) {
  std::stringstream s(
      "dist,fp_ampl1,fp_ampl2,fp_ampl3,cir_power,rxpacc,class\n"
      "5,2000,2100,1900,300,123,LOS\n"
      "5,2000,2100,1900,300,123,FOG\n"
      "5,-3,2100,1900,300,123,NLOS\n"
      "0,2000,2100,1900,300,123,MP\n"
      "5,2000,nan,1900,300,123,MP\n"
      "5,2000,2100,1900,300,0,MP\n"
      "5,2000,2100,1900\n"
      "6,2000,2100,1900,300,123,MP\n");
  Diagnostics diag;
  CsvReader reader(s, "t.csv", diag);
  const auto rows = read_channel_table(reader);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].label, ChannelClass::kMp);
  EXPECT_TRUE(std::isnan(rows[0].reading.max_noise));  // absent column: missing, not 0
  EXPECT_EQ(diag.count(IssueKind::kInvalidValue), 4);
  EXPECT_EQ(diag.count(IssueKind::kNonFinite), 1);
  EXPECT_EQ(diag.count(IssueKind::kMalformed), 1);
  ASSERT_FALSE(diag.issues().empty());
  EXPECT_EQ(diag.issues()[0].line, 3);
  EXPECT_NE(diag.issues()[0].message.find("class"), std::string::npos) << diag.issues()[0].str();
  EXPECT_NE(diag.issues()[1].message.find("fp_ampl1"), std::string::npos) << diag.issues()[1].str();
}

TEST(ChannelTableIo, LabelsOutsideOneToThreeAreRejected) {
  std::stringstream s("Dist,FPAmp1,Label\n5,2000,4\n5,2000,1.5\n5,2000,0\n5,2000,3\n");
  Diagnostics diag;
  CsvReader reader(s, "t.csv", diag);
  const auto rows = read_channel_table(reader);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].label, ChannelClass::kMp);
  EXPECT_EQ(diag.count(IssueKind::kInvalidValue), 3);
}

TEST(ChannelTableIo, SimulatedDiagnosticsAreABinaryTable) {
  // The simulator's diagnostics.csv: our register names, no dist, the truth in `los`.
  std::stringstream s(
      "t,tag,anchor,fp_power,rx_power,fp_ampl1,fp_ampl2,fp_ampl3,cir_power,rxpacc,std_noise,los,excess\n"
      "0,T,A,-90,-87,14000,14500,16000,21000,981,8,1,0\n"
      "0,T,B,-100,-90,6900,6800,6500,11000,1005,8,0,1.18\n"
      "0,T,C,-100,-90,6900,6800,6500,11000,1005,8,2,1.18\n");
  Diagnostics diag;
  CsvReader reader(s, "diagnostics.csv", diag);
  const auto rows = read_channel_table(reader);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].label, ChannelClass::kLos);
  EXPECT_EQ(rows[1].label, ChannelClass::kNlos);
  EXPECT_DOUBLE_EQ(rows[1].reading.fp_ampl1, 6900.0);
  EXPECT_TRUE(std::isnan(rows[1].reading.dist));
  EXPECT_EQ(diag.count(IssueKind::kInvalidValue), 1);
  ASSERT_EQ(diag.issues().size(), 1u);
  EXPECT_NE(diag.issues()[0].message.find("los must be 1 or 0, got 2"), std::string::npos)
      << diag.issues()[0].message;
}

TEST(ChannelTableIo, AFileWithoutChannelColumnsIsFatal) {
  std::stringstream s("t,x,y\n0,1,2\n");
  Diagnostics diag;
  CsvReader reader(s, "t.csv", diag);
  EXPECT_THROW(read_channel_table(reader), ReadError);
}

TEST(ChannelTableIo, WrittenTablesReadBackWithTheirClasses) {
  std::stringstream in(
      "Dist,FP,FPAmp1,FPAmp2,FPAmp3,CIR,stdN,maxN,preamCnt,Label\n"
      "5.36,47561,2229,2343,2238,321,8,230,123,1\n"
      "7.5,47000,600,700,650,150,10,220,121,2\n");
  Diagnostics diag;
  CsvReader reader(in, "t.csv", diag);
  const auto rows = read_channel_table(reader);
  const std::vector<ChannelClass> predicted{ChannelClass::kMp, ChannelClass::kNlos};
  const std::vector<nlos::ClassProbabilities> p{{0.2, 0.1, 0.7}, {0.0, 1.0, 0.0}};
  std::stringstream out;
  write_channel_table(out, rows, predicted, p);
  CsvReader back_reader(out, "out.csv", diag);
  const auto back = read_channel_table(back_reader);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_TRUE(diag.empty());
  EXPECT_EQ(back[0].label, ChannelClass::kMp);
  EXPECT_EQ(back[1].label, ChannelClass::kNlos);
  EXPECT_EQ(back[0].reading.fp_index, 47561);
  EXPECT_EQ(back[1].reading.dist, 7.5);
  EXPECT_NE(out.str().find("p_LOS,p_NLOS,p_MP"), std::string::npos);
}

}  // namespace
}  // namespace rtls::io
