// Zone events in the SQLite history file (table zone_events, docs/server.md §History). Events are
// rare next to fixes, so the store has its own small queue, writer thread and connections instead of
// sharing the fixes' batching: the WAL journal lets the two writers take turns (busy timeout), and a
// worker thread that raises an event never waits for the disk.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rtls/serve/zone_events.hpp"

namespace rtls::serve {

struct ZoneEventQuery {
  std::string tag, zone;                 ///< empty = any
  double since = -1e300, until = 1e300;  ///< on the event's t, inclusive
  int limit = 1000;
};

struct StoredZoneEvent {
  ZoneEvent event;
  double stored = 0.0;  ///< unix time it was committed
};

struct ZoneEventCounters {
  uint64_t queued = 0, committed = 0, shed = 0, errors = 0, pruned = 0;
  std::string last_error;
};

class ZoneEventStore {
 public:
  /// Opens (creating the table if needed) the history database at `path`; HistoryError if it cannot.
  /// Rows whose `stored` is older than `retention` s are deleted (≤ 0 keeps them all).
  ZoneEventStore(const std::filesystem::path& path, double retention, std::function<double()> clock = {});
  ~ZoneEventStore();  ///< commits what is queued
  ZoneEventStore(const ZoneEventStore&) = delete;
  ZoneEventStore& operator=(const ZoneEventStore&) = delete;

  /// Queues one event; never blocks on the disk. false = shed (more than kMaxQueue waiting).
  bool push(const ZoneEvent& event);
  /// Blocks until every event pushed before the call is committed (or failed, counted).
  void flush();
  /// Matching events ordered by t, then insertion; HistoryError if the read fails.
  std::vector<StoredZoneEvent> query(const ZoneEventQuery& q) const;
  ZoneEventCounters counters() const;

  static constexpr size_t kMaxQueue = 65536;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rtls::serve
