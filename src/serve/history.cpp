#include "rtls/serve/history.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <thread>
#include <utility>

#include "sqlite_rows.hpp"

namespace rtls::serve {

using detail::column_double;
using detail::column_text;
using detail::row_to_fix;
using detail::split_anchors;
namespace {

using detail::Db;
using detail::Stmt;

constexpr int kPruneChunk = 100000;  // rows per DELETE, so that a large prune never stalls the writer long

// Column order shared by the INSERT and every SELECT (row_to_fix reads by these indices).
constexpr const char* kColumns =
    "tag, t, x, y, z, cov_xx, cov_xy, cov_xz, cov_yy, cov_yz, cov_zz, floor, method, flags, n_meas, "
    "residual, "
    "iterations, anchors, stored";

constexpr const char* kFixesSchema = R"sql(
CREATE TABLE IF NOT EXISTS fixes (
  id INTEGER PRIMARY KEY,
  tag TEXT NOT NULL,
  t REAL NOT NULL,
  x REAL, y REAL, z REAL,
  cov_xx REAL, cov_xy REAL, cov_xz REAL, cov_yy REAL, cov_yz REAL, cov_zz REAL,
  floor INTEGER NOT NULL,
  method TEXT NOT NULL,
  flags INTEGER NOT NULL,
  n_meas INTEGER NOT NULL,
  residual REAL,
  iterations INTEGER NOT NULL,
  anchors TEXT NOT NULL,
  stored REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS fixes_tag_t ON fixes(tag, t);
CREATE INDEX IF NOT EXISTS fixes_stored ON fixes(stored);
)sql";

double system_clock_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

struct Row {
  Fix fix;
  int floor = -1;
  std::chrono::steady_clock::time_point pushed;
};

void join_anchors(const std::vector<std::string>& anchors, std::string& out) {
  out.clear();
  for (size_t i = 0; i < anchors.size(); ++i) {
    if (i) out += '|';
    out += anchors[i];
  }
}

}  // namespace

struct History::Impl {
  HistoryOptions opt;
  std::string where;  // the path, as errors name it

  Db wdb, rdb;
  Stmt insert, begin, commit, rollback, prune;
  mutable std::mutex read_mutex;
  mutable Stmt q_tag, q_all, q_first_tag, q_next_tag, q_latest;

  std::mutex m;
  std::condition_variable wake, done;
  std::deque<Row> queue;
  std::chrono::steady_clock::time_point first_wait;  // when the oldest queued row arrived
  uint64_t accepted = 0, processed = 0;              // rows pushed / rows committed or failed
  uint64_t flush_gen = 0, done_gen = 0;              // flush() requests made / served by a finished pass
  bool stop = false;
  HistoryCounters counters;
  double last_prune = 0.0;
  std::string anchors_text;  // the writer's reused buffer for the '|'-joined anchors
  std::thread writer;

  double now() const { return opt.clock ? opt.clock() : system_clock_now(); }

  [[noreturn]] void fail(sqlite3* db, const std::string& what) const {
    throw HistoryError(where + ": " + what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
  }
  void exec(sqlite3* db, const char* sql) {
    char* msg = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
      std::string text = msg ? msg : sqlite3_errmsg(db);
      sqlite3_free(msg);
      throw HistoryError(where + ": " + text);
    }
  }
  void prepare(sqlite3* db, Stmt& st, const std::string& sql) const {
    if (sqlite3_prepare_v3(db, sql.c_str(), -1, SQLITE_PREPARE_PERSISTENT, &st.s, nullptr) != SQLITE_OK)
      fail(db, "preparing \"" + sql + "\"");
  }
  int user_version(sqlite3* db) {
    Stmt st;
    prepare(db, st, "PRAGMA user_version");
    if (sqlite3_step(st.s) != SQLITE_ROW) fail(db, "reading the schema version");
    return sqlite3_column_int(st.s, 0);
  }

  void open_writer() {
    if (sqlite3_open_v2(where.c_str(), &wdb.db,
                        SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                        nullptr) != SQLITE_OK)
      fail(wdb.db, "cannot open");
    sqlite3_extended_result_codes(wdb.db, 1);
    sqlite3_busy_timeout(wdb.db, 2000);
    // The first statement reads the header: a file that is not a database fails here.
    exec(wdb.db, "PRAGMA journal_mode=WAL");
    exec(wdb.db, "PRAGMA synchronous=NORMAL");
    const int version = user_version(wdb.db);
    if (version > detail::kHistorySchemaVersion)
      throw HistoryError(where + ": schema version " + std::to_string(version) +
                         " is newer than this build's (" + std::to_string(detail::kHistorySchemaVersion) +
                         ")");
    exec(wdb.db, "BEGIN IMMEDIATE");
    exec(wdb.db, kFixesSchema);
    exec(wdb.db, ("PRAGMA user_version=" + std::to_string(detail::kHistorySchemaVersion)).c_str());
    exec(wdb.db, "COMMIT");
    if (opt.max_bytes > 0) {
      Stmt ps;
      prepare(wdb.db, ps, "PRAGMA page_size");
      if (sqlite3_step(ps.s) != SQLITE_ROW) fail(wdb.db, "reading the page size");
      const auto pages =
          std::max<uint64_t>(1, opt.max_bytes / static_cast<uint64_t>(sqlite3_column_int(ps.s, 0)));
      exec(wdb.db, ("PRAGMA max_page_count=" + std::to_string(pages)).c_str());
    }
    prepare(wdb.db, insert,
            std::string("INSERT INTO fixes(") + kColumns + ") VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
    prepare(wdb.db, begin, "BEGIN");
    prepare(wdb.db, commit, "COMMIT");
    prepare(wdb.db, rollback, "ROLLBACK");
    prepare(
        wdb.db, prune,
        "DELETE FROM fixes WHERE id IN (SELECT id FROM fixes WHERE stored < ?1 ORDER BY stored LIMIT ?2)");
  }

  void open_reader() {
    if (sqlite3_open_v2(where.c_str(), &rdb.db, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr) !=
        SQLITE_OK)
      fail(rdb.db, "cannot open for reading");
    sqlite3_busy_timeout(rdb.db, 2000);
    const std::string select = std::string("SELECT ") + kColumns + " FROM fixes ";
    prepare(rdb.db, q_tag, select + "WHERE tag = ?1 AND t >= ?2 AND t <= ?3 ORDER BY t, id LIMIT ?4");
    prepare(rdb.db, q_all, select + "WHERE t >= ?2 AND t <= ?3 ORDER BY t, id LIMIT ?4");
    // latest(): hop from tag to tag along the (tag, t) index instead of scanning every row.
    prepare(rdb.db, q_first_tag, "SELECT tag FROM fixes ORDER BY tag LIMIT 1");
    prepare(rdb.db, q_next_tag, "SELECT tag FROM fixes WHERE tag > ?1 ORDER BY tag LIMIT 1");
    prepare(rdb.db, q_latest, select + "WHERE tag = ?1 ORDER BY t DESC, id DESC LIMIT 1");
  }

  // Binds one row; false if SQLite refused a value. Texts are bound without a copy (SQLITE_STATIC): the row,
  // the method name (static storage) and `anchors` outlive the step that reads them.
  bool bind(const Row& r, double stored, std::string& anchors) {
    sqlite3_stmt* s = insert.s;
    const Fix& f = r.fix;
    int i = 1;
    auto text = [&](std::string_view v) {
      return sqlite3_bind_text(s, i++, v.data(), static_cast<int>(v.size()), SQLITE_STATIC) == SQLITE_OK;
    };
    auto real = [&](double v) { return sqlite3_bind_double(s, i++, v) == SQLITE_OK; };
    auto integer = [&](int64_t v) { return sqlite3_bind_int64(s, i++, v) == SQLITE_OK; };
    join_anchors(f.anchors, anchors);
    return text(f.tag) && real(f.t) && real(f.p.x()) && real(f.p.y()) && real(f.p.z()) && real(f.cov(0, 0)) &&
           real(f.cov(0, 1)) && real(f.cov(0, 2)) && real(f.cov(1, 1)) && real(f.cov(1, 2)) &&
           real(f.cov(2, 2)) && integer(r.floor) && text(method_name(f.method)) && integer(f.flags) &&
           integer(f.n_meas) && real(f.residual) && integer(f.iterations) && text(anchors) && real(stored);
  }

  bool step_done(Stmt& st) {
    const int rc = sqlite3_step(st.s);
    sqlite3_reset(st.s);
    return rc == SQLITE_DONE;
  }

  void record_error(const std::string& what, uint64_t lost) {
    const std::string text = where + ": " + what + ": " + sqlite3_errmsg(wdb.db);
    std::lock_guard lk(m);
    ++counters.errors;
    counters.failed += lost;
    counters.last_error = text;
  }

  void write_batch(const std::vector<Row>& rows) {
    const double stored = now();
    if (!step_done(begin)) return record_error("BEGIN", rows.size());
    for (const Row& r : rows) {
      const bool ok = bind(r, stored, anchors_text) && step_done(insert);
      sqlite3_clear_bindings(insert.s);
      if (!ok) {
        record_error("INSERT", rows.size());
        if (!sqlite3_get_autocommit(wdb.db)) step_done(rollback);
        return;
      }
    }
    if (!step_done(commit)) {
      record_error("COMMIT", rows.size());
      if (!sqlite3_get_autocommit(wdb.db)) step_done(rollback);
      return;
    }
    std::lock_guard lk(m);
    counters.committed += rows.size();
    ++counters.batches;
  }

  void prune_if_due() {
    if (opt.retention <= 0.0) return;
    const double t = now();
    if (t - last_prune < opt.prune_interval) return;
    last_prune = t;
    uint64_t removed = 0;
    for (;;) {
      sqlite3_bind_double(prune.s, 1, t - opt.retention);
      sqlite3_bind_int(prune.s, 2, kPruneChunk);
      if (!step_done(prune)) return record_error("retention DELETE", 0);
      const int n = sqlite3_changes(wdb.db);
      removed += static_cast<uint64_t>(n);
      if (n < kPruneChunk) break;
    }
    std::lock_guard lk(m);
    counters.pruned += removed;
  }

  void run() {
    std::vector<Row> batch;
    batch.reserve(static_cast<size_t>(opt.batch_rows));
    const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(opt.flush_interval));
    const auto idle = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(std::clamp(opt.prune_interval, 0.01, 1.0)));
    std::unique_lock lk(m);
    for (;;) {
      if (queue.empty()) {
        if (stop) break;
        wake.wait_for(lk, idle, [&] { return stop || !queue.empty() || flush_gen != done_gen; });
        if (!queue.empty() && !stop && flush_gen == done_gen) continue;  // a first row: wait for the batch
      } else {
        wake.wait_until(lk, first_wait + interval, [&] {
          return stop || flush_gen != done_gen || queue.size() >= static_cast<size_t>(opt.batch_rows);
        });
      }
      const uint64_t gen = flush_gen;
      const size_t n = std::min(queue.size(), static_cast<size_t>(opt.batch_rows));
      for (size_t i = 0; i < n; ++i) {
        batch.push_back(std::move(queue.front()));
        queue.pop_front();
      }
      // Rows left behind waited since first_wait already: they go out in the next batch at once.
      lk.unlock();
      if (!batch.empty()) write_batch(batch);
      prune_if_due();
      lk.lock();
      processed += batch.size();
      done_gen = gen;
      batch.clear();
      done.notify_all();
    }
  }
};

History::History(const HistoryOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.opt = options;
  d.where = options.path.string();
  if (d.where.empty()) throw HistoryError("history: no database path given");
  if (options.batch_rows < 1) throw HistoryError(d.where + ": batch_rows must be at least 1");
  if (!(options.flush_interval > 0.0)) throw HistoryError(d.where + ": flush_interval must be positive");
  if (options.max_queue < 1) throw HistoryError(d.where + ": max_queue must be at least 1");
  if (!(options.max_lag > 0.0)) throw HistoryError(d.where + ": max_lag must be positive");
  d.open_writer();
  d.open_reader();
  d.last_prune = -std::numeric_limits<double>::infinity();
  d.writer = std::thread([&d] { d.run(); });
}

History::~History() {
  {
    std::lock_guard lk(impl_->m);
    impl_->stop = true;
  }
  impl_->wake.notify_all();
  impl_->writer.join();
  // Impl's members go in reverse order: the statements are finalized before their connections close.
}

bool History::push(const Fix& fix, int floor) {
  Impl& d = *impl_;
  const bool bad = std::any_of(fix.anchors.begin(), fix.anchors.end(),
                               [](const std::string& a) { return a.find('|') != std::string::npos; });
  const auto now = std::chrono::steady_clock::now();
  Row row{fix, floor, now};  // copied before taking the lock that the pipelines share
  std::unique_lock lk(d.m);
  if (bad) {
    ++d.counters.invalid;
    d.counters.last_error = d.where + ": fix of tag '" + fix.tag + "': an anchor id contains '|'";
    return false;
  }
  if (d.queue.size() >= d.opt.max_queue) {
    ++d.counters.shed;
    return false;
  }
  // The writer waits up to flush_interval for a batch on purpose: that wait is not falling behind.
  const double max_lag = std::max(d.opt.max_lag, 2.0 * d.opt.flush_interval);
  if (!d.queue.empty() && std::chrono::duration<double>(now - d.queue.front().pushed).count() > max_lag) {
    ++d.counters.shed;
    ++d.counters.shed_lag;
    return false;
  }
  const bool first = d.queue.empty();
  if (first) d.first_wait = std::chrono::steady_clock::now();
  d.queue.push_back(std::move(row));
  ++d.accepted;
  ++d.counters.queued;
  // The writer sleeps while idle and until a batch is full or its first row has waited flush_interval.
  const bool wake = first || d.queue.size() == static_cast<size_t>(d.opt.batch_rows);
  lk.unlock();
  if (wake) d.wake.notify_one();
  return true;
}

void History::flush() {
  Impl& d = *impl_;
  std::unique_lock lk(d.m);
  const uint64_t target = d.accepted;
  const uint64_t gen = ++d.flush_gen;
  d.wake.notify_one();
  // A pass that starts after this request also runs the prune check, so flush() is a barrier for it too.
  d.done.wait(lk, [&] { return d.done_gen >= gen && d.processed >= target; });
}

namespace {

// Runs a prepared read to the end, resetting it whatever happens.
std::vector<StoredFix> collect(sqlite3* db, sqlite3_stmt* s, const std::string& where, size_t max_rows) {
  struct Reset {
    sqlite3_stmt* s;
    ~Reset() {
      sqlite3_reset(s);
      sqlite3_clear_bindings(s);
    }
  } reset{s};
  std::vector<StoredFix> out;
  int rc = SQLITE_DONE;
  while (out.size() < max_rows && (rc = sqlite3_step(s)) == SQLITE_ROW) out.push_back(row_to_fix(s, where));
  if (out.size() < max_rows && rc != SQLITE_DONE)
    throw HistoryError(where + ": query: " + sqlite3_errmsg(db));
  return out;
}

}  // namespace

std::vector<StoredFix> History::query(std::string_view tag, double from, double to, int limit) const {
  const Impl& d = *impl_;
  std::lock_guard lk(d.read_mutex);
  sqlite3_stmt* s = tag.empty() ? d.q_all.s : d.q_tag.s;
  if (!tag.empty()) sqlite3_bind_text(s, 1, tag.data(), static_cast<int>(tag.size()), SQLITE_TRANSIENT);
  sqlite3_bind_double(s, 2, from);
  sqlite3_bind_double(s, 3, to);
  sqlite3_bind_int64(s, 4, limit > 0 ? limit : -1);
  return collect(d.rdb.db, s, d.where, std::numeric_limits<size_t>::max());
}

std::vector<StoredFix> History::latest() const {
  const Impl& d = *impl_;
  std::lock_guard lk(d.read_mutex);
  std::vector<StoredFix> out;
  std::string tag;
  for (sqlite3_stmt* next = d.q_first_tag.s;; next = d.q_next_tag.s) {
    if (next == d.q_next_tag.s)
      sqlite3_bind_text(next, 1, tag.data(), static_cast<int>(tag.size()), SQLITE_TRANSIENT);
    const int rc = sqlite3_step(next);
    if (rc == SQLITE_ROW) tag = column_text(next, 0);
    sqlite3_reset(next);
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) throw HistoryError(d.where + ": latest: " + sqlite3_errmsg(d.rdb.db));
    sqlite3_bind_text(d.q_latest.s, 1, tag.data(), static_cast<int>(tag.size()), SQLITE_TRANSIENT);
    auto one = collect(d.rdb.db, d.q_latest.s, d.where, 1);
    out.insert(out.end(), one.begin(), one.end());
  }
  return out;
}

HistoryCounters History::counters() const {
  std::lock_guard lk(impl_->m);
  HistoryCounters c = impl_->counters;
  c.pending = impl_->queue.size();
  c.lag = impl_->queue.empty()
              ? 0.0
              : std::chrono::duration<double>(std::chrono::steady_clock::now() - impl_->queue.front().pushed)
                    .count();
  return c;
}

}  // namespace rtls::serve
