// Problems found while reading input files. Real logs contain the odd broken line; a reader reports
// each problem here with its file:line and goes on, so that one bad line never costs the rest of a
// file. In strict mode the first error stops the read instead (the CLI turns that into a non-zero
// exit). docs/formats.md ("Error handling") is the user-facing description.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rtls::io {

enum class IssueKind : uint8_t {
  kMalformed,      ///< wrong number of fields, non-numeric number, unknown method/flag name, empty field
  kNonFinite,      ///< NaN or ±inf where a finite number is required
  kInvalidValue,   ///< a number out of its domain (negative sigma, idA == idB, ...)
  kUnknownAnchor,  ///< an anchor / sensor id that the anchor set does not contain
  kTimeBackwards,  ///< t smaller than the previous accepted t of the same tag
  kDuplicateId,    ///< an anchor id defined twice
  kLineTooLong,    ///< a line above the reader's line limit (csv.hpp kMaxLineBytes); skipped unread
  kEpochSplit,     ///< warning: an epoch held more than kMaxMeasurements and was split (nothing lost)
  kOutOfOrder,     ///< warning: streaming, a record earlier than one of another tag already read
  kSamePosition,   ///< warning: an anchor at exactly the position of another (a copy-paste slip?)
  kMissingColumn,  ///< fatal: a required header column is missing, or there is no header at all
  kUnknownFormat,  ///< fatal: the format could not be detected from the header
  kCannotOpen,     ///< fatal: the file could not be opened
};
inline constexpr int kIssueKindCount = 13;

/// Warnings lose nothing; errors skip one record; fatal issues stop reading the file.
enum class Severity : uint8_t { kWarning, kError, kFatal };

Severity severity(IssueKind kind);
/// Short name used in summaries ("malformed", "unknown anchor", ...).
std::string_view kind_name(IssueKind kind);

/// Default size of an excerpt of input text quoted in a message, in output bytes.
inline constexpr size_t kExcerptBytes = 72;

/// Input text made safe and short for a message: a file may hold anything, and a message goes to a
/// terminal. Valid UTF-8 is kept; control bytes become \t, \r, \n or \xNN, bytes that are not
/// valid UTF-8 become \xNN, a backslash becomes \\ (so the escapes are unambiguous), and C1 controls,
/// bidirectional overrides and line separators, which terminals or editors act on, become \u{XXXX}.
/// The result is at most `max` bytes plus "…" when the text was cut (never inside a character or
/// an escape). Every message of the io layer that quotes input quotes it through this.
std::string excerpt(std::string_view text, size_t max = kExcerptBytes);

struct Issue {
  std::string file;  ///< as given to the reader; empty for issues not tied to a file
  int line = 0;      ///< 1-based physical line (comments and blank lines count); 0 = whole file
  IssueKind kind = IssueKind::kMalformed;
  std::string message;

  /// "file:line: kind: message" (location parts omitted when unknown).
  std::string str() const;
};

/// Thrown for a fatal issue, and for the first error in strict mode. what() is Issue::str().
class ReadError : public std::runtime_error {
 public:
  explicit ReadError(Issue issue);
  const Issue& issue() const { return issue_; }

 private:
  Issue issue_;
};

enum class Policy : uint8_t {
  kLenient,  ///< report, skip the record, continue (default)
  kStrict,   ///< the first error throws ReadError
};

/// Collects issues of one or more reads. Counts every issue; stores the first kMaxStored in full so
/// that a file of garbage cannot exhaust memory.
class Diagnostics {
 public:
  static constexpr int kMaxStored = 1000;

  explicit Diagnostics(Policy policy = Policy::kLenient) : policy_(policy) {}

  /// Records the issue and calls the listener; then throws ReadError if it is fatal, or an error
  /// while the policy is strict.
  void report(Issue issue);
  void report(std::string_view file, int line, IssueKind kind, std::string message);

  /// Called for every issue as it is reported (e.g. to print it at once).
  void set_listener(std::function<void(const Issue&)> listener) { listener_ = std::move(listener); }

  Policy policy() const { return policy_; }
  bool strict() const { return policy_ == Policy::kStrict; }
  int count(IssueKind kind) const { return counts_[static_cast<size_t>(kind)]; }
  int errors() const;  ///< issues of severity kError = records skipped
  int warnings() const;
  int total() const;
  bool empty() const { return total() == 0; }
  std::span<const Issue> issues() const { return issues_; }

  /// "skipped 3 records: 2 malformed, 1 unknown anchor" (+ "; 1 warning: 1 epoch split"), or
  /// "no problems".
  std::string summary() const;

 private:
  Policy policy_;
  std::array<int, kIssueKindCount> counts_{};
  std::vector<Issue> issues_;
  std::function<void(const Issue&)> listener_;
};

}  // namespace rtls::io
