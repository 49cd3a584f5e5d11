// Recent rejected input and failures of the server, by kind ("http_ingest", "udp", "mqtt", ...):
// the last 16 of each with their time for /api/health `errors`, and a warning in the log that is
// rate-limited per kind, so that a sender spraying bad datagrams neither floods the log nor hides
// what went wrong first. Messages come from untrusted input: they are made printable and capped.
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace rtls::serve {

struct ErrorRecord {
  double t = 0.0;  ///< unix time
  std::string message;
};

struct ErrorKind {
  std::string name;
  uint64_t count = 0;       ///< every note of this kind
  uint64_t suppressed = 0;  ///< notes not logged (rate limit) since the last logged line
  std::deque<ErrorRecord> recent;
  double last_logged = -std::numeric_limits<double>::infinity();
};

class ErrorLog {
 public:
  static constexpr size_t kRecent = 16;
  static constexpr size_t kMaxMessage = 300;  ///< bytes kept of one message
  static constexpr size_t kMaxKinds = 32;     ///< kinds are the server's own names, not input

  /// log_interval: s between two logged lines of one kind (0 = every note is logged).
  explicit ErrorLog(double log_interval = 10.0) : interval_(log_interval) {}

  /// Records `message` under `kind` at `now` (unix time). Returns the line to log, or "" when the
  /// rate limit holds it back; a logged line after held-back ones says how many.
  std::string note(std::string_view kind, std::string_view message, double now);
  std::vector<ErrorKind> snapshot() const;

 private:
  mutable std::mutex mutex_;
  std::vector<ErrorKind> kinds_;
  double interval_;
};

}  // namespace rtls::serve
