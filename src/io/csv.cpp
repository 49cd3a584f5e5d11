#include "rtls/io/csv.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "rtls/core/types.hpp"

namespace rtls::io {
namespace {

std::string_view trim(std::string_view s) {
  constexpr std::string_view kBlank = " \t\r";
  const auto b = s.find_first_not_of(kBlank);
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(kBlank);
  return s.substr(b, e - b + 1);
}

bool is_skipped_line(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

// Only the start of an over-long line is known; a comment is recognised by its first byte.
bool is_comment_start(std::string_view start) {
  const auto b = start.find_first_not_of(" \t");
  return b != std::string_view::npos && start[b] == '#';
}

constexpr std::string_view kBom = "\xEF\xBB\xBF";

}  // namespace

void split_fields(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  while (true) {
    const auto comma = line.find(',');
    out.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
}

std::optional<double> parse_number(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  // Out-of-range magnitudes (1e999) are reported by from_chars as an error; treat them as ±inf so
  // that they get the non-finite diagnostic rather than "not a number".
  if (ec == std::errc::result_out_of_range && ptr == text.data() + text.size())
    return text.front() == '-' ? -HUGE_VAL : HUGE_VAL;
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

int CsvHeader::find(std::string_view name) const {
  for (int i = 0; i < size(); ++i)
    if (names[static_cast<size_t>(i)] == name) return i;
  return -1;
}

std::string CsvHeader::joined() const {
  std::string out;
  for (const auto& n : names) {
    if (!out.empty()) out += ',';
    out += n;
  }
  return out;
}

std::ifstream open_input(const std::filesystem::path& path, Diagnostics& diag) {
  std::ifstream in(path);
  if (!in) diag.report(path.string(), 0, IssueKind::kCannotOpen, std::strerror(errno));
  return in;
}

CsvReader::CsvReader(std::istream& in, std::string file, Diagnostics& diag, size_t max_line)
    : in_(in),
      file_(std::move(file)),
      diag_(diag),
      max_line_(max_line),
      buffer_(std::make_unique_for_overwrite<char[]>(max_line + 2)) {
  while (true) {
    const LineRead read = read_line();
    if (read == LineRead::kEnd) break;
    if (read == LineRead::kTooLong) {
      if (is_comment_start(text_)) continue;
      // Fatal, so this throws: a file whose header cannot be read has no columns to locate.
      diag_.report(file_, line_, IssueKind::kMissingColumn,
                   fmt::format("the header line is {} bytes, longer than the limit of {} bytes (starts '{}')",
                               long_bytes_, max_line_, excerpt(text_)));
    }
    if (is_skipped_line(text_)) continue;
    header_line_ = line_;
    split_fields(text_, fields_);
    for (auto f : fields_) header_.names.emplace_back(f);
    return;
  }
  diag_.report(file_, 0, IssueKind::kMissingColumn, "no header line (empty file)");
}

CsvReader::LineRead CsvReader::read_line() {
  // The buffer holds max_line_ + 1 bytes and a NUL, so a line of exactly max_line_ bytes plus a CR
  // still fits; a line that fills it without reaching its LF is over the limit.
  const auto capacity = static_cast<std::streamsize>(max_line_ + 2);
  in_.getline(buffer_.get(), capacity);
  const std::streamsize got = in_.gcount();
  if (got == 0) return LineRead::kEnd;  // end of the text (an empty line still extracts its LF)
  if (line_ < std::numeric_limits<int>::max()) ++line_;  // a file of 2^31 blank lines must not overflow
  size_t n = static_cast<size_t>(got);
  bool cut = false;
  if (in_.fail() && !in_.eof()) {
    // The buffer filled before the LF: drop the rest of the line unread.
    in_.clear();
    in_.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    long_bytes_ = n + static_cast<size_t>(in_.gcount()) - (in_.eof() ? 0 : 1);
    cut = true;
  } else if (!in_.eof()) {
    --n;  // gcount counts the LF, which is not stored
  }
  text_ = std::string_view(buffer_.get(), n);
  if (line_ == 1 && text_.starts_with(kBom)) text_.remove_prefix(kBom.size());
  if (!cut && text_.ends_with('\r')) text_.remove_suffix(1);
  if (!cut && text_.size() > max_line_) {
    long_bytes_ = text_.size();
    cut = true;
  }
  return cut ? LineRead::kTooLong : LineRead::kLine;
}

bool CsvReader::next() {
  while (true) {
    const LineRead read = read_line();
    if (read == LineRead::kEnd) break;
    if (read == LineRead::kTooLong) {
      if (!is_comment_start(text_))
        report(IssueKind::kLineTooLong, fmt::format("line is {} bytes, longer than the limit of {} bytes "
                                                    "(starts '{}'); skipped",
                                                    long_bytes_, max_line_, excerpt(text_)));
      continue;
    }
    if (is_skipped_line(text_)) continue;
    split_fields(text_, fields_);
    return true;
  }
  fields_.clear();
  return false;
}

int CsvReader::require(std::string_view name) const {
  const int col = header_.find(name);
  if (col < 0)
    diag_.report(file_, header_line_, IssueKind::kMissingColumn,
                 fmt::format("required column '{}' missing (header: {})", name, excerpt(header_.joined())));
  return col;
}

void CsvReader::report(IssueKind kind, std::string message) const {
  diag_.report(file_, line_, kind, std::move(message));
}

std::optional<double> TimeOrder::backwards(std::string_view tag, double t) {
  auto it = last_.find(std::string(tag));
  if (it == last_.end()) {
    last_.emplace(std::string(tag), t);
    return std::nullopt;
  }
  if (t < it->second) return it->second;
  it->second = t;
  return std::nullopt;
}

RowParser::RowParser(const CsvReader& reader) : reader_(reader) {
  const int got = static_cast<int>(reader.fields().size());
  const int want = reader.header().size();
  if (got != want) fail(IssueKind::kMalformed, fmt::format("expected {} fields, got {}", want, got));
}

double RowParser::parse(int col, std::string_view name, bool finite) {
  if (!ok_ || col < 0) return kNaN;
  const std::string_view field = reader_.fields()[static_cast<size_t>(col)];
  if (field.empty()) {
    fail(IssueKind::kMalformed, fmt::format("empty field '{}'", name));
    return kNaN;
  }
  const auto value = parse_number(field);
  if (!value) {
    fail(IssueKind::kMalformed, fmt::format("'{}' is not a number: '{}'", name, excerpt(field)));
    return kNaN;
  }
  if (finite && !std::isfinite(*value)) {
    fail(IssueKind::kNonFinite, fmt::format("'{}' is not finite: '{}'", name, excerpt(field)));
    return kNaN;
  }
  return *value;
}

double RowParser::number(int col, std::string_view name) { return parse(col, name, true); }
double RowParser::any_number(int col, std::string_view name) { return parse(col, name, false); }

double RowParser::number_or(int col, std::string_view name, double fallback) {
  if (!has(col)) return fallback;
  return parse(col, name, true);
}

std::string_view RowParser::text(int col, std::string_view name) {
  if (!ok_ || col < 0) return {};
  const std::string_view field = reader_.fields()[static_cast<size_t>(col)];
  if (field.empty()) fail(IssueKind::kMalformed, fmt::format("empty field '{}'", name));
  return field;
}

std::string_view RowParser::text_or(int col, std::string_view fallback) const {
  return has(col) ? reader_.fields()[static_cast<size_t>(col)] : fallback;
}

bool RowParser::has(int col) const {
  return ok_ && col >= 0 && !reader_.fields()[static_cast<size_t>(col)].empty();
}

void RowParser::fail(IssueKind kind, std::string message) {
  if (!ok_) return;
  ok_ = false;
  kind_ = kind;
  message_ = std::move(message);
}

void RowParser::check_time(TimeOrder& order, std::string_view tag, double t) {
  if (!ok_) return;
  if (const auto prev = order.backwards(tag, t))
    fail(IssueKind::kTimeBackwards,
         fmt::format("t = {} is before t = {} of the previous record of tag '{}'", t, *prev, excerpt(tag)));
}

bool RowParser::accept() const {
  if (!ok_) reader_.report(kind_, message_);
  return ok_;
}

}  // namespace rtls::io
