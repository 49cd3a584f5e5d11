#include "rtls/io/diagnostics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <limits>

#include "rtls/core/utf8.hpp"

namespace rtls::io {

Severity severity(IssueKind kind) {
  switch (kind) {
    case IssueKind::kEpochSplit:
    case IssueKind::kOutOfOrder:
    case IssueKind::kSamePosition:
      return Severity::kWarning;
    case IssueKind::kMissingColumn:
    case IssueKind::kUnknownFormat:
    case IssueKind::kCannotOpen:
      return Severity::kFatal;
    default:
      return Severity::kError;
  }
}

std::string_view kind_name(IssueKind kind) {
  switch (kind) {
    case IssueKind::kMalformed:
      return "malformed";
    case IssueKind::kNonFinite:
      return "non-finite";
    case IssueKind::kInvalidValue:
      return "invalid value";
    case IssueKind::kUnknownAnchor:
      return "unknown anchor";
    case IssueKind::kTimeBackwards:
      return "time backwards";
    case IssueKind::kDuplicateId:
      return "duplicate id";
    case IssueKind::kLineTooLong:
      return "line too long";
    case IssueKind::kEpochSplit:
      return "epoch split";
    case IssueKind::kOutOfOrder:
      return "out of order";
    case IssueKind::kSamePosition:
      return "same position";
    case IssueKind::kMissingColumn:
      return "missing column";
    case IssueKind::kUnknownFormat:
      return "unknown format";
    case IssueKind::kCannotOpen:
      return "cannot open";
  }
  return "unknown";
}

namespace {

/// Code points that are valid text but that a terminal or an editor acts on: C1 controls (some
/// terminals take U+009B as CSI), bidirectional embeddings, overrides and isolates (they reorder
/// what is shown), line and paragraph separators, and a byte order mark inside the text.
bool is_hidden_control(char32_t cp) {
  return (cp >= 0x80 && cp <= 0x9F) || (cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069) ||
         cp == 0x2028 || cp == 0x2029 || cp == 0x200E || cp == 0x200F || cp == 0xFEFF;
}

}  // namespace

std::string excerpt(std::string_view text, size_t max) {
  std::string out;
  out.reserve(std::min(text.size(), max) + 8);
  std::string piece;
  size_t i = 0;
  while (i < text.size()) {
    const auto b = static_cast<unsigned char>(text[i]);
    size_t used = 1;
    piece.clear();
    if (b == '\\') {
      piece = "\\\\";
    } else if (b == '\t') {
      piece = "\\t";
    } else if (b == '\r') {
      piece = "\\r";
    } else if (b == '\n') {
      piece = "\\n";
    } else if (b < 0x20 || b == 0x7F) {
      piece = fmt::format("\\x{:02x}", b);
    } else if (b < 0x80) {
      piece.assign(1, static_cast<char>(b));
    } else {
      char32_t cp = 0;
      used = utf8_sequence(text.substr(i), cp);
      if (used == 0) {
        used = 1;
        piece = fmt::format("\\x{:02x}", b);
      } else if (is_hidden_control(cp)) {
        piece = fmt::format("\\u{{{:04x}}}", static_cast<uint32_t>(cp));
      } else {
        piece.assign(text.substr(i, used));
      }
    }
    if (out.size() + piece.size() > max) {
      out += "\u2026";
      return out;
    }
    out += piece;
    i += used;
  }
  return out;
}

std::string Issue::str() const {
  std::string out;
  if (!file.empty()) out = line > 0 ? fmt::format("{}:{}: ", file, line) : fmt::format("{}: ", file);
  out += fmt::format("{}: {}", kind_name(kind), message);
  return out;
}

ReadError::ReadError(Issue issue) : std::runtime_error(issue.str()), issue_(std::move(issue)) {}

void Diagnostics::report(Issue issue) {
  // Saturates: a multi-gigabyte file of bad lines must not overflow the count.
  if (int& n = counts_[static_cast<size_t>(issue.kind)]; n < std::numeric_limits<int>::max()) ++n;
  if (listener_) listener_(issue);
  const Severity s = severity(issue.kind);
  const bool stop = s == Severity::kFatal || (s == Severity::kError && strict());
  if (stop) {
    if (static_cast<int>(issues_.size()) < kMaxStored) issues_.push_back(issue);
    throw ReadError(std::move(issue));
  }
  if (static_cast<int>(issues_.size()) < kMaxStored) issues_.push_back(std::move(issue));
}

void Diagnostics::report(std::string_view file, int line, IssueKind kind, std::string message) {
  report(Issue{std::string(file), line, kind, std::move(message)});
}

namespace {

int saturated(int64_t n) { return static_cast<int>(std::min<int64_t>(n, std::numeric_limits<int>::max())); }

int sum_of(const std::array<int, kIssueKindCount>& counts, Severity wanted) {
  int64_t n = 0;
  for (int k = 0; k < kIssueKindCount; ++k)
    if (severity(static_cast<IssueKind>(k)) == wanted) n += counts[static_cast<size_t>(k)];
  return saturated(n);
}

std::string list_of(const std::array<int, kIssueKindCount>& counts, Severity wanted) {
  std::string out;
  for (int k = 0; k < kIssueKindCount; ++k) {
    const auto kind = static_cast<IssueKind>(k);
    const int n = counts[static_cast<size_t>(k)];
    if (n == 0 || severity(kind) != wanted) continue;
    if (!out.empty()) out += ", ";
    out += fmt::format("{} {}", n, kind_name(kind));
  }
  return out;
}

}  // namespace

int Diagnostics::errors() const { return sum_of(counts_, Severity::kError); }
int Diagnostics::warnings() const { return sum_of(counts_, Severity::kWarning); }
int Diagnostics::total() const {
  int64_t n = 0;
  for (int c : counts_) n += c;
  return saturated(n);
}

std::string Diagnostics::summary() const {
  if (empty()) return "no problems";
  std::vector<std::string> parts;
  if (const int n = errors(); n > 0)
    parts.push_back(
        fmt::format("skipped {} record{}: {}", n, n == 1 ? "" : "s", list_of(counts_, Severity::kError)));
  if (const int n = warnings(); n > 0)
    parts.push_back(
        fmt::format("{} warning{}: {}", n, n == 1 ? "" : "s", list_of(counts_, Severity::kWarning)));
  if (const int n = sum_of(counts_, Severity::kFatal); n > 0)
    parts.push_back(fmt::format("{} fatal: {}", n, list_of(counts_, Severity::kFatal)));
  std::string out;
  for (const auto& p : parts) {
    if (!out.empty()) out += "; ";
    out += p;
  }
  return out;
}

}  // namespace rtls::io
