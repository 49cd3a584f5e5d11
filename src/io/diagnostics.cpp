#include "rtls/io/diagnostics.hpp"

#include <fmt/format.h>

namespace rtls::io {

Severity severity(IssueKind kind) {
  switch (kind) {
    case IssueKind::kEpochSplit:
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
    case IssueKind::kEpochSplit:
      return "epoch split";
    case IssueKind::kMissingColumn:
      return "missing column";
    case IssueKind::kUnknownFormat:
      return "unknown format";
    case IssueKind::kCannotOpen:
      return "cannot open";
  }
  return "unknown";
}

std::string Issue::str() const {
  std::string out;
  if (!file.empty()) out = line > 0 ? fmt::format("{}:{}: ", file, line) : fmt::format("{}: ", file);
  out += fmt::format("{}: {}", kind_name(kind), message);
  return out;
}

ReadError::ReadError(Issue issue) : std::runtime_error(issue.str()), issue_(std::move(issue)) {}

void Diagnostics::report(Issue issue) {
  ++counts_[static_cast<size_t>(issue.kind)];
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

int sum_of(const std::array<int, kIssueKindCount>& counts, Severity wanted) {
  int n = 0;
  for (int k = 0; k < kIssueKindCount; ++k)
    if (severity(static_cast<IssueKind>(k)) == wanted) n += counts[static_cast<size_t>(k)];
  return n;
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
  int n = 0;
  for (int c : counts_) n += c;
  return n;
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
