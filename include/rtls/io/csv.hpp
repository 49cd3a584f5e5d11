// The CSV dialect shared by every file format: a required header line, comma-separated fields,
// '#' comment lines and blank lines anywhere, columns located by header name (so extra columns are
// ignored and column order is free). No quoting: ids and names never contain commas.
// The pieces here are what the format readers are built from; they report through Diagnostics.
// A file is read one line at a time into a fixed buffer, so that memory does not depend on the
// text: a hostile or broken file (one line of 200 MB, a binary file) costs at most kMaxLineBytes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "rtls/io/diagnostics.hpp"

namespace rtls::io {

/// Longest line the readers accept, in bytes without the line end (a CR before the LF is not
/// counted either); real rows are a few hundred bytes at most, so only garbage reaches it. A data line
/// above the limit is a kLineTooLong error (skipped and counted; the following lines are read); a
/// header above it is fatal (kMissingColumn); a comment line above it is skipped like any comment.
inline constexpr size_t kMaxLineBytes = 64 * 1024;

/// Splits a line at commas and trims spaces, tabs and CR (CRLF files) around each field.
void split_fields(std::string_view line, std::vector<std::string_view>& out);

/// Parses a decimal number; a leading '+' is allowed, trailing characters are not. NaN and ±inf
/// parse (the caller decides whether they are acceptable, so that they get their own diagnostic).
std::optional<double> parse_number(std::string_view text);

struct CsvHeader {
  std::vector<std::string> names;

  /// Index of the column, -1 if absent (the first one if a name repeats).
  int find(std::string_view name) const;
  int size() const { return static_cast<int>(names.size()); }
  std::string joined() const;
};

/// Opens a file for reading; reports kCannotOpen (fatal, throws ReadError) if that fails.
std::ifstream open_input(const std::filesystem::path& path, Diagnostics& diag);

/// Line-by-line reader of one CSV text. The first line that is neither blank nor a comment is the
/// header; next() then steps through the data rows. A UTF-8 byte order mark at the start of the
/// text is skipped, and lines may end in LF or CRLF. Memory is one buffer of max_line bytes plus the
/// fields of the current row, whatever the size of the text.
class CsvReader {
 public:
  /// Reads the header; reports kMissingColumn (fatal) if the text has none or if the header line
  /// is longer than max_line.
  CsvReader(std::istream& in, std::string file, Diagnostics& diag, size_t max_line = kMaxLineBytes);
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  /// Advances to the next data row; false at the end of the text. Lines longer than max_line are
  /// reported (kLineTooLong) and skipped without being held in memory.
  bool next();

  const CsvHeader& header() const { return header_; }
  int header_line() const { return header_line_; }
  /// Physical line of the current row (1-based).
  int line() const { return line_; }
  std::span<const std::string_view> fields() const { return fields_; }
  const std::string& file() const { return file_; }
  Diagnostics& diagnostics() const { return diag_; }

  /// Index of a required column; reports kMissingColumn (fatal) naming it and the header if absent.
  int require(std::string_view name) const;
  /// Reports an issue at the current line.
  void report(IssueKind kind, std::string message) const;

 private:
  enum class LineRead { kEnd, kLine, kTooLong };
  /// Reads the next physical line into buffer_ and text_; for an over-long line text_ is its start
  /// and long_bytes_ its length, the rest has been discarded.
  LineRead read_line();

  std::istream& in_;
  std::string file_;
  Diagnostics& diag_;
  size_t max_line_;
  std::unique_ptr<char[]> buffer_;  ///< max_line_ + 2 bytes: the line, a CR and getline's NUL
  std::string_view text_;
  size_t long_bytes_ = 0;
  std::vector<std::string_view> fields_;
  CsvHeader header_;
  int line_ = 0;
  int header_line_ = 0;
};

/// Enforces non-decreasing time per tag. Equal times are fine (an epoch holds many records).
class TimeOrder {
 public:
  /// The previous time of the tag if t goes backwards (t is then not taken); otherwise records t.
  std::optional<double> backwards(std::string_view tag, double t);

 private:
  std::unordered_map<std::string, double> last_;
};

/// Converts the fields of the reader's current row. Remembers only the first problem so that the
/// row is reported once and skipped; later calls after a problem return placeholders.
class RowParser {
 public:
  /// Also checks that the row has as many fields as the header.
  explicit RowParser(const CsvReader& reader);

  /// Required finite number.
  double number(int col, std::string_view name);
  /// Number that may be NaN / inf (e.g. an unknown covariance in a fix file).
  double any_number(int col, std::string_view name);
  /// Optional finite number: column absent (col < 0) or empty field → fallback.
  double number_or(int col, std::string_view name, double fallback);
  /// Required non-empty text.
  std::string_view text(int col, std::string_view name);
  /// Optional text: column absent or field empty → fallback.
  std::string_view text_or(int col, std::string_view fallback) const;
  /// Whether the field is present and non-empty.
  bool has(int col) const;

  /// Records a problem found by the caller (first one wins).
  void fail(IssueKind kind, std::string message);
  /// If the row is fine so far, checks its time against the tag's previous one (last check).
  void check_time(TimeOrder& order, std::string_view tag, double t);

  bool ok() const { return ok_; }
  /// Reports the problem (if any) at the reader's line; returns ok().
  bool accept() const;

 private:
  double parse(int col, std::string_view name, bool finite);

  const CsvReader& reader_;
  bool ok_ = true;
  IssueKind kind_ = IssueKind::kMalformed;
  std::string message_;
};

}  // namespace rtls::io
