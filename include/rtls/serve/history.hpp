// Fix history in SQLite (WAL journal): fixes are queued without blocking the pipelines and written
// by one writer thread in batched transactions; a committed batch survives a crash or kill of the
// server (WAL + synchronous=NORMAL). Retention deletes fixes older than the retention period (by
// the wall-clock time they were stored). Queries run on their own read connection, so REST requests
// never wait for the writer.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/core/fix.hpp"

namespace rtls::serve {

class HistoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct HistoryOptions {
  std::filesystem::path path;      ///< database file (created with its schema if missing)
  double retention = 7 * 86400.0;  ///< s; ≤ 0 = keep for ever
  int batch_rows = 4096;           ///< rows per transaction at most
  double flush_interval = 0.2;     ///< s; the writer commits at least this often when rows wait
  size_t max_queue = 1 << 20;      ///< queued rows; push() beyond this sheds (and counts) the row
  /// s; while the oldest queued row has waited longer than this the writer is behind and push()
  /// sheds (and counts) new rows. It bounds what a kill -9 can lose to about max_lag of fixes plus
  /// one batch, at any rate (docs/server.md §Durability). At least 2 × flush_interval is used.
  double max_lag = 1.0;
  double prune_interval = 10.0;   ///< s; how often the retention prune runs
  uint64_t max_bytes = 0;         ///< database size cap (PRAGMA max_page_count); 0 = none. Writes
                                  ///< beyond it fail and are counted, never crash
  std::function<double()> clock;  ///< unix time for `stored` and retention; empty = the system clock
};

struct StoredFix {
  Fix fix;
  int floor = -1;       ///< -1 = no floor (single-level site)
  double stored = 0.0;  ///< unix time it was committed
};

struct HistoryCounters {
  uint64_t queued = 0, committed = 0, shed = 0, batches = 0, errors = 0, pruned = 0;
  uint64_t failed = 0;     ///< queued rows lost because their transaction failed (see last_error)
  uint64_t invalid = 0;    ///< fixes refused by push() (an anchor id containing '|')
  uint64_t shed_lag = 0;   ///< of `shed`: rows shed because the writer was more than max_lag behind
  uint64_t pending = 0;    ///< rows queued now
  double lag = 0.0;        ///< s the oldest queued row has waited
  std::string last_error;  ///< "<path>: <what failed>: <sqlite message>"
};

class History {
 public:
  /// Opens or creates the database; HistoryError naming the path if it cannot.
  explicit History(const HistoryOptions& options);
  ~History();  ///< commits what is queued, then closes
  History(const History&) = delete;
  History& operator=(const History&) = delete;

  /// Queues one fix; thread-safe, never blocks on the disk. false = shed (queue full) or invalid,
  /// counted either way.
  bool push(const Fix& fix, int floor);
  /// Blocks until every fix pushed before the call is committed (or its transaction failed, which
  /// counters() reports); also runs a retention prune if one is due.
  void flush();
  /// Fixes of one tag (empty = all tags) with from ≤ t ≤ to, in time order (then insertion order),
  /// at most limit rows (limit ≤ 0 = no limit). HistoryError if the read fails.
  std::vector<StoredFix> query(std::string_view tag, double from, double to, int limit) const;
  /// The latest stored fix of every tag (restores GET /api/tags after a restart).
  std::vector<StoredFix> latest() const;
  HistoryCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rtls::serve
