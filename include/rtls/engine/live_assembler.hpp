// Live epoch assembly: measurements of one blink / ranging round arrive one by one (each anchor or
// gateway reports its own) and are collected into the tag's epoch. Unlike engine/epoch_grouping.hpp,
// which sees a whole file, this runs on a stream and must decide without the future:
//   - a tag's open epoch collects parts whose measurement time lies within `window` of its first
//     part; a part beyond that closes it, and so does the wall clock once the epoch has waited
//     `max_wait` since its first part arrived (expire());
//   - a part older than the tag's last closed epoch is late: counted and dropped (its epoch has been
//     solved already); a part earlier than the open epoch's first, but within the window, is
//     out of order: accepted and counted;
//   - a measurement of an anchor (pair, sensor) already in the open epoch is a duplicate: counted
//     and dropped;
//   - an epoch that has heard every anchor of the site (a range from each, or a TDOA of each against
//     the reference) is complete and closes at once — no waiting for parts that cannot come;
//   - an epoch never holds more than kMaxMeasurements: the part that would overflow it closes it.
// Nothing else is dropped, and every drop is counted. Single-threaded: one assembler per worker.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>

#include "rtls/core/measurement.hpp"

namespace rtls::engine {

struct AssemblerOptions {
  double window = 0.005;    ///< s of measurement time: the parts of one blink / round
  double max_wait = 0.020;  ///< s of wall time an open epoch waits for more parts
  int anchors = 0;          ///< anchors of the site (0 = unknown: epochs close by time only)
};

struct AssemblerCounters {
  uint64_t parts = 0;         ///< parts offered
  uint64_t measurements = 0;  ///< measurements accepted into epochs
  uint64_t epochs = 0;        ///< epochs closed
  uint64_t late = 0;          ///< measurements dropped: older than the tag's last closed epoch
  uint64_t duplicate = 0;     ///< measurements dropped: the anchor was already in the epoch
  uint64_t out_of_order = 0;  ///< measurements accepted although earlier than the epoch's first
  uint64_t invalid = 0;       ///< parts dropped: non-finite time or no tag
  uint64_t full = 0;          ///< epochs closed early because they reached kMaxMeasurements
  uint64_t complete = 0;      ///< epochs closed at once because every anchor had reported
  void add(const AssemblerCounters& o);
};

/// Called with every closed epoch and the arrival (wall) time of its last part.
class EpochSink {
 public:
  virtual ~EpochSink() = default;
  virtual void on_epoch(const Epoch& epoch, double arrival) = 0;
};

class LiveAssembler {
 public:
  explicit LiveAssembler(const AssemblerOptions& options = {}) : options_(options) {}

  /// Adds the measurements of `part` (one tag, time part.t) that arrived at wall time `arrival`.
  void add(const Epoch& part, double arrival, EpochSink& sink);
  /// Closes every epoch that has waited max_wait or longer at wall time `now`.
  void expire(double now, EpochSink& sink);
  /// Closes every open epoch (shutdown, end of a replay).
  void flush(EpochSink& sink);
  /// Marks that the tag had a complete epoch at t (solved without assembly): older parts are late
  /// (for tags that have sent parts before).
  void note_complete(const std::string& tag, double t);
  /// Drops everything known of the tag, its open epoch included (an evicted tag, or one whose clock
  /// was re-anchored: engine/time_guard.hpp).
  void forget(const std::string& tag) { tags_.erase(tag); }

  const AssemblerCounters& counters() const { return counters_; }
  int open_epochs() const;

 private:
  struct TagState {
    Epoch epoch;  ///< the open epoch (empty when none); epoch.t = sum of part times until closed
    bool open = false;
    int parts = 0;
    double t_first = 0.0, t_min = 0.0;
    double first_arrival = 0.0, last_arrival = 0.0;
    double last_closed = -1e300;
  };
  void close(TagState& s, EpochSink& sink);
  bool has_duplicate(const TagState& s, const Epoch& part) const;

  AssemblerOptions options_;
  std::unordered_map<std::string, TagState> tags_;
  AssemblerCounters counters_;
};

}  // namespace rtls::engine
