// Hostile and odd input: over-long lines, byte order marks, CRLF, control bytes and invalid UTF-8 in
// the text that error messages quote. The reader must stay bounded in memory and in what it prints.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <streambuf>

#include "rtls/io/anchors_io.hpp"
#include "rtls/io/csv.hpp"
#include "rtls/io/importers.hpp"
#include "rtls/io/measurements_io.hpp"

namespace rtls::io {
namespace {

AnchorSet two_anchors() {
  AnchorSet a;
  a.add({"A0", Vec3(0, 0, 2), 0.0});
  a.add({"A1", Vec3(5, 0, 2), 0.0});
  return a;
}

std::vector<MeasRecord> read_ranges_text(const std::string& text, Diagnostics& diag) {
  std::istringstream in(text);
  CsvReader reader(in, "m.csv", diag);
  return read_ranges(reader, two_anchors());
}

bool contains(const std::string& text, std::string_view part) { return text.find(part) != std::string::npos; }

/// True if the text has a byte that a terminal would act on (C0 control or DEL).
bool has_raw_control(std::string_view text) {
  for (char c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) return true;
  return false;
}

/// A text of `lines` lines, each `width` bytes of 'x' followed by LF, generated as it is read: a
/// reader that held a line (or the text) in memory would need width * lines bytes.
class GeneratedText : public std::streambuf {
 public:
  GeneratedText(std::string head, size_t width, size_t lines, std::string tail)
      : head_(std::move(head)), tail_(std::move(tail)), width_(width), lines_(lines), chunk_(4096, 'x') {}

 protected:
  int_type underflow() override {
    if (stage_ == 0) {
      stage_ = 1;
      if (!head_.empty()) return serve(head_.data(), head_.size());
    }
    while (stage_ == 1 && done_lines_ < lines_) {
      if (done_in_line_ < width_) {
        const size_t n = std::min(chunk_.size(), width_ - done_in_line_);
        done_in_line_ += n;
        return serve(chunk_.data(), n);
      }
      done_in_line_ = 0;
      ++done_lines_;
      return serve(&newline_, 1);
    }
    if (stage_ == 1) {
      stage_ = 2;
      if (!tail_.empty()) return serve(tail_.data(), tail_.size());
    }
    return traits_type::eof();
  }

 private:
  int_type serve(char* data, size_t n) {
    setg(data, data, data + n);
    return traits_type::to_int_type(*data);
  }
  std::string head_, tail_;
  size_t width_, lines_;
  std::string chunk_;
  char newline_ = '\n';
  int stage_ = 0;
  size_t done_lines_ = 0, done_in_line_ = 0;
};

TEST(InputLimits, OverLongLineIsCountedWithItsLineAndTheFollowingLinesAreRead) {
  const std::string long_line = "1," + std::string(kMaxLineBytes + 10, 'T') + ",A0,4,0.1\n";
  const std::string text = "t,tag,anchor,range,sigma\n1,T,A0,3,0.1\n" + long_line + "2,T,A1,5,0.1\n";
  Diagnostics diag;
  const auto recs = read_ranges_text(text, diag);
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[0].line, 2);
  EXPECT_EQ(recs[1].line, 4);
  EXPECT_EQ(recs[1].range()->range, 5.0);
  EXPECT_EQ(diag.count(IssueKind::kLineTooLong), 1);
  EXPECT_EQ(diag.errors(), 1);
  ASSERT_EQ(diag.issues().size(), 1u);
  const Issue& issue = diag.issues()[0];
  EXPECT_EQ(issue.file, "m.csv");
  EXPECT_EQ(issue.line, 3);
  EXPECT_TRUE(issue.str().starts_with("m.csv:3: line too long: ")) << issue.str();
  EXPECT_TRUE(contains(issue.message, std::to_string(kMaxLineBytes))) << issue.message;
  EXPECT_TRUE(contains(issue.message, std::to_string(long_line.size() - 1))) << issue.message;
  EXPECT_EQ(diag.summary(), "skipped 1 record: 1 line too long");
}

TEST(InputLimits, LineAtTheLimitIsReadAndOneByteMoreIsNot) {
  const size_t limit = 32;
  const std::string head = "t,tag,anchor,range\n";
  const auto row = [](size_t width) {
    std::string r = "1,T,A0,";
    return r + std::string(width - r.size() - 1, '0') + "5";
  };
  // The CR of a CRLF line does not count towards the limit.
  const std::string text = head + row(limit) + "\n" + row(limit) + "\r\n" + row(limit + 1) + "\n" +
                           row(limit + 1) + "\r\n" + row(limit + 100) + "\n";
  std::istringstream in(text);
  Diagnostics diag;
  CsvReader reader(in, "w.csv", diag, limit);
  const auto recs = read_ranges(reader, two_anchors());
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[0].range()->range, 5.0);
  EXPECT_EQ(recs[1].line, 3);
  EXPECT_EQ(diag.count(IssueKind::kLineTooLong), 3);
  ASSERT_EQ(diag.issues().size(), 3u);
  EXPECT_EQ(diag.issues()[0].line, 4);
  EXPECT_EQ(diag.issues()[1].line, 5);
  EXPECT_EQ(diag.issues()[2].line, 6);
  EXPECT_TRUE(contains(diag.issues()[2].message, "line is 132 bytes")) << diag.issues()[2].message;
}

TEST(InputLimits, OverLongLastLineWithoutNewlineAndOverLongCommentLines) {
  const std::string comment = "  # " + std::string(200, 'c') + "\n";
  const std::string text = comment + "t,tag,anchor,range\n" + comment + "1,T,A0,3\n" + std::string(100, '9');
  std::istringstream in(text);
  Diagnostics diag;
  CsvReader reader(in, "c.csv", diag, 64);
  EXPECT_EQ(reader.header_line(), 2);
  const auto recs = read_ranges(reader, two_anchors());
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(recs[0].line, 4);
  ASSERT_EQ(diag.issues().size(), 1u);  // comments are not records: an over-long one is just skipped
  EXPECT_EQ(diag.issues()[0].kind, IssueKind::kLineTooLong);
  EXPECT_EQ(diag.issues()[0].line, 5);
}

TEST(InputLimits, OverLongLineInStrictModeStops) {
  const std::string text = "t,tag,anchor,range\n" + std::string(kMaxLineBytes + 1, '1') + "\n1,T,A0,3\n";
  Diagnostics diag(Policy::kStrict);
  try {
    read_ranges_text(text, diag);
    FAIL() << "expected ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.issue().kind, IssueKind::kLineTooLong);
    EXPECT_EQ(e.issue().line, 2);
  }
}

TEST(InputLimits, OverLongHeaderIsFatalAndNamesTheFileAndTheLimit) {
  const std::string text = "# a comment\n" + std::string(3 * kMaxLineBytes, 'h') + "\n1,2,3\n";
  std::istringstream in(text);
  Diagnostics diag;
  try {
    CsvReader reader(in, "big.csv", diag);
    FAIL() << "expected ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.issue().kind, IssueKind::kMissingColumn);
    EXPECT_EQ(e.issue().file, "big.csv");
    EXPECT_EQ(e.issue().line, 2);
    const std::string what = e.what();
    EXPECT_TRUE(what.starts_with("big.csv:2: missing column: the header line is ")) << what;
    EXPECT_TRUE(contains(what, "limit of " + std::to_string(kMaxLineBytes) + " bytes")) << what;
    EXPECT_LT(what.size(), 300u);
  }
  EXPECT_EQ(diag.count(IssueKind::kMissingColumn), 1);
}

TEST(InputLimits, HugeLinesAreSkippedWithoutHoldingThem) {
  // 64 MiB in two lines: the reader walks through it with its fixed buffer.
  GeneratedText text("t,tag,anchor,range\n", size_t{32} << 20, 2, "1,T,A0,3\n");
  std::istream in(&text);
  Diagnostics diag;
  CsvReader reader(in, "huge.csv", diag);
  const auto recs = read_ranges(reader, two_anchors());
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(recs[0].line, 4);
  ASSERT_EQ(diag.count(IssueKind::kLineTooLong), 2);
  EXPECT_TRUE(contains(diag.issues()[0].message, "line is 33554432 bytes")) << diag.issues()[0].message;
  for (const auto& issue : diag.issues()) EXPECT_LT(issue.str().size(), 300u);
}

TEST(InputLimits, ByteOrderMarkIsSkipped) {
  std::istringstream in("\xEF\xBB\xBFid,x,y,z\nA0,1,2,3\n");
  Diagnostics diag;
  CsvReader reader(in, "bom.csv", diag);
  EXPECT_EQ(reader.header().names.front(), "id");
  const AnchorSet anchors = read_anchors(reader);
  ASSERT_EQ(anchors.size(), 1);
  EXPECT_EQ(anchors[0].id, "A0");
  EXPECT_TRUE(diag.empty()) << diag.summary();
}

TEST(InputLimits, ByteOrderMarkWithCrlfAndBeforeAComment) {
  std::istringstream in(
      "\xEF\xBB\xBF# made on Windows\r\nt,tag,anchor,range\r\n1,T,A0,3\r\n\r\n2,T,A1,4\r\n");
  Diagnostics diag;
  CsvReader reader(in, "win.csv", diag);
  EXPECT_EQ(reader.header_line(), 2);
  EXPECT_EQ(detect_format(reader.header()), Format::kRanges);
  const auto recs = read_ranges(reader, two_anchors());
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[1].line, 5);
  EXPECT_EQ(recs[1].range()->range, 4.0);
  EXPECT_TRUE(diag.empty()) << diag.summary();
}

TEST(InputLimits, ByteOrderMarkOnlyCountsAtTheStart) {
  std::istringstream in(
      "t,tag,anchor,range\n\xEF\xBB\xBF"
      "1,T,A0,3\n");
  Diagnostics diag;
  CsvReader reader(in, "mid.csv", diag);
  EXPECT_TRUE(read_ranges(reader, two_anchors()).empty());
  ASSERT_EQ(diag.issues().size(), 1u);
  EXPECT_EQ(diag.issues()[0].message, "'t' is not a number: '\\u{feff}1'");
}

TEST(InputLimits, ControlBytesAndInvalidUtf8InABadLineAreEscaped) {
  const std::string text =
      "t,tag,anchor,range\n"
      "1,T,A\x1b[2J\xff\xc3\x28\x07,3\n"        // an unknown anchor id with ESC, BEL and bad UTF-8
      "2,T,A0,\x1b]0;owned\x07\t9\n"            // a number field with an OSC title sequence
      "3,\xe2\x80\xaeT\xc2\x9b,A0,x\x7f\x01\n"  // a tag with a bidi override and a C1 CSI
      "4,T,A0,3\n";
  Diagnostics diag;
  const auto recs = read_ranges_text(text, diag);
  ASSERT_EQ(recs.size(), 1u);
  ASSERT_EQ(diag.issues().size(), 3u);
  EXPECT_EQ(diag.issues()[0].message, "unknown anchor 'A\\x1b[2J\\xff\\xc3(\\x07'");
  EXPECT_EQ(diag.issues()[1].message, "'range' is not a number: '\\x1b]0;owned\\x07\\t9'");
  EXPECT_EQ(diag.issues()[2].message, "'range' is not a number: 'x\\x7f\\x01'");
  for (const auto& issue : diag.issues()) EXPECT_FALSE(has_raw_control(issue.str())) << issue.str();

  std::istringstream in2("t,tag,anchor,range\n2,\xe2\x80\xaeT\xc2\x9b,A0,3\n1,\xe2\x80\xaeT\xc2\x9b,A0,3\n");
  Diagnostics diag2;
  CsvReader reader(in2, "bidi.csv", diag2);
  read_ranges(reader, two_anchors());
  ASSERT_EQ(diag2.issues().size(), 1u);
  EXPECT_EQ(diag2.issues()[0].message,
            "t = 1 is before t = 2 of the previous record of tag '\\u{202e}T\\u{009b}'");
}

TEST(InputLimits, ErrorExcerptIsBoundedForAOneMegabyteBadLine) {
  const std::string junk(1 << 20, 'Z');
  // Once as one over-long line, once as a bad field of a line that fits a larger limit.
  for (const size_t limit : {kMaxLineBytes, size_t{2} << 20}) {
    const std::string text = "t,tag,anchor,range\n1,T," + junk + ",3\n1,T,A0," + junk + "\n";
    std::istringstream in(text);
    Diagnostics diag;
    CsvReader reader(in, "junk.csv", diag, limit);
    EXPECT_TRUE(read_ranges(reader, two_anchors()).empty());
    ASSERT_EQ(diag.issues().size(), 2u);
    for (const auto& issue : diag.issues()) {
      EXPECT_LT(issue.str().size(), 256u) << issue.str().substr(0, 300);
      EXPECT_TRUE(contains(issue.message, "ZZZZ\xe2\x80\xa6")) << issue.message.substr(0, 300);
    }
  }
}

TEST(InputLimits, HeaderQuotedInFatalMessagesIsBoundedAndEscaped) {
  const std::string header = "x\x1b[31m" + std::string(5000, 'y') + ",z";
  std::istringstream in(header + "\n1,2\n");
  Diagnostics diag;
  CsvReader reader(in, "h.csv", diag);
  for (const auto& call : {0, 1}) {
    try {
      if (call == 0)
        reader.require("t");
      else
        read_measurements(reader, two_anchors(), std::nullopt);
      FAIL() << "expected ReadError";
    } catch (const ReadError& e) {
      const std::string what = e.what();
      EXPECT_LT(what.size(), 250u) << what;
      EXPECT_FALSE(has_raw_control(what)) << what;
      EXPECT_TRUE(contains(what, "x\\x1b[31myyy")) << what;
    }
  }
}

}  // namespace
}  // namespace rtls::io
