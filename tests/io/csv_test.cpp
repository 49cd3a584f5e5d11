#include "rtls/io/csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace rtls::io {
namespace {

TEST(Csv, SplitTrimsBlanksAndCarriageReturn) {
  std::vector<std::string_view> f;
  split_fields(" a , b,\tc\r", f);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0], "a");
  EXPECT_EQ(f[1], "b");
  EXPECT_EQ(f[2], "c");
  split_fields("a,,", f);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[1], "");
  EXPECT_EQ(f[2], "");
}

TEST(Csv, ParseNumber) {
  EXPECT_EQ(parse_number("1.5"), 1.5);
  EXPECT_EQ(parse_number("+2"), 2.0);
  EXPECT_EQ(parse_number("-3e-3"), -3e-3);
  EXPECT_FALSE(parse_number(""));
  EXPECT_FALSE(parse_number("1.5x"));
  EXPECT_FALSE(parse_number("abc"));
  EXPECT_FALSE(parse_number("1,5"));
  EXPECT_TRUE(std::isnan(*parse_number("nan")));
  EXPECT_TRUE(std::isinf(*parse_number("-inf")));
  EXPECT_TRUE(std::isinf(*parse_number("1e999")));
}

TEST(Csv, ReaderSkipsCommentsAndBlankLinesAndCountsPhysicalLines) {
  std::istringstream in("# comment\n\n  # indented comment\nt, x ,y\n1,2,3\n\n# c\n4,5,6\r\n");
  Diagnostics diag;
  CsvReader reader(in, "f.csv", diag);
  EXPECT_EQ(reader.header_line(), 4);
  EXPECT_EQ(reader.header().joined(), "t,x,y");
  EXPECT_EQ(reader.header().find("x"), 1);
  EXPECT_EQ(reader.header().find("z"), -1);
  ASSERT_TRUE(reader.next());
  EXPECT_EQ(reader.line(), 5);
  ASSERT_TRUE(reader.next());
  EXPECT_EQ(reader.line(), 8);
  EXPECT_EQ(reader.fields()[2], "6");
  EXPECT_FALSE(reader.next());
  EXPECT_TRUE(diag.empty());
}

TEST(Csv, EmptyFileIsFatal) {
  std::istringstream in("# only a comment\n\n");
  Diagnostics diag;
  try {
    CsvReader reader(in, "empty.csv", diag);
    FAIL() << "expected ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.issue().kind, IssueKind::kMissingColumn);
    EXPECT_EQ(e.issue().file, "empty.csv");
  }
  EXPECT_EQ(diag.count(IssueKind::kMissingColumn), 1);
}

TEST(Csv, RequireNamesTheColumnAndTheHeader) {
  std::istringstream in("a,b\n");
  Diagnostics diag;
  CsvReader reader(in, "h.csv", diag);
  try {
    reader.require("t");
    FAIL() << "expected ReadError";
  } catch (const ReadError& e) {
    EXPECT_STREQ(e.what(), "h.csv:1: missing column: required column 't' missing (header: a,b)");
  }
}

TEST(Csv, MissingFileIsFatal) {
  Diagnostics diag;
  EXPECT_THROW(open_input("/nonexistent/dir/file.csv", diag), ReadError);
  EXPECT_EQ(diag.count(IssueKind::kCannotOpen), 1);
}

TEST(Csv, RowParserKeepsFirstProblem) {
  std::istringstream in("a,b,c\n1,x,nan\n");
  Diagnostics diag;
  CsvReader reader(in, "r.csv", diag);
  ASSERT_TRUE(reader.next());
  RowParser row(reader);
  EXPECT_EQ(row.number(0, "a"), 1.0);
  row.number(1, "b");
  row.number(2, "c");
  EXPECT_FALSE(row.accept());
  ASSERT_EQ(diag.issues().size(), 1u);
  EXPECT_EQ(diag.issues()[0].kind, IssueKind::kMalformed);
  EXPECT_EQ(diag.issues()[0].str(), "r.csv:2: malformed: 'b' is not a number: 'x'");
}

TEST(Csv, TimeOrderIsPerTag) {
  TimeOrder order;
  EXPECT_FALSE(order.backwards("a", 1.0));
  EXPECT_FALSE(order.backwards("b", 0.5));  // another tag may be behind
  EXPECT_FALSE(order.backwards("a", 1.0));  // equal is fine
  EXPECT_EQ(order.backwards("a", 0.9), 1.0);
  EXPECT_FALSE(order.backwards("a", 1.1));  // the rejected time did not move the clock
}

}  // namespace
}  // namespace rtls::io
