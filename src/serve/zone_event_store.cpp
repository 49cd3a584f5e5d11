#include "rtls/serve/zone_event_store.hpp"

#include <sqlite3.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <thread>

#include "rtls/serve/history.hpp"
#include "sqlite_rows.hpp"

namespace rtls::serve {
namespace {

using detail::Db;
using detail::Stmt;

constexpr const char* kZoneSchema = R"sql(
CREATE TABLE IF NOT EXISTS zone_events (
  id INTEGER PRIMARY KEY,
  tag TEXT NOT NULL, zone TEXT NOT NULL,
  event TEXT NOT NULL,
  reason TEXT,
  t REAL NOT NULL, since REAL NOT NULL,
  x REAL, y REAL, z REAL,
  floor INTEGER NOT NULL,
  stored REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS zone_events_t ON zone_events(t);
CREATE INDEX IF NOT EXISTS zone_events_tag_t ON zone_events(tag, t);
)sql";

constexpr const char* kColumns = "tag, zone, event, reason, t, since, x, y, z, floor, stored";

using detail::column_double;
using detail::column_text;

ZoneEventKind kind_of(const std::string& name) {
  if (name == "exit") return ZoneEventKind::kExit;
  if (name == "dwell") return ZoneEventKind::kDwell;
  return ZoneEventKind::kEnter;
}

}  // namespace

struct ZoneEventStore::Impl {
  std::string where;
  double retention = 0.0;
  std::function<double()> clock;
  Db wdb, rdb;
  Stmt insert, prune;
  mutable std::mutex read_mutex;
  mutable Stmt select;

  std::mutex m;
  std::condition_variable wake, done;
  std::deque<ZoneEvent> queue;
  uint64_t accepted = 0, processed = 0;
  bool stop = false;
  ZoneEventCounters counters;
  double last_prune = -std::numeric_limits<double>::infinity();
  std::thread writer;

  double now() const {
    return clock ? clock()
                 : std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  }
  [[noreturn]] void fail(sqlite3* db, const std::string& what) const {
    throw HistoryError(where + ": " + what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
  }
  void exec(sqlite3* db, const char* sql) {
    char* msg = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
      const std::string text = msg ? msg : sqlite3_errmsg(db);
      sqlite3_free(msg);
      throw HistoryError(where + ": " + text);
    }
  }
  void prepare(sqlite3* db, Stmt& st, const std::string& sql) const {
    if (sqlite3_prepare_v3(db, sql.c_str(), -1, SQLITE_PREPARE_PERSISTENT, &st.s, nullptr) != SQLITE_OK)
      fail(db, "preparing \"" + sql + "\"");
  }
  void open() {
    if (sqlite3_open_v2(where.c_str(), &wdb.db,
                        SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                        nullptr) != SQLITE_OK)
      fail(wdb.db, "cannot open");
    // The fixes' writer holds the write lock for one batch at a time: wait for it rather than fail.
    sqlite3_busy_timeout(wdb.db, 5000);
    exec(wdb.db, "PRAGMA journal_mode=WAL");
    exec(wdb.db, "PRAGMA synchronous=NORMAL");
    exec(wdb.db, kZoneSchema);
    prepare(wdb.db, insert,
            std::string("INSERT INTO zone_events(") + kColumns + ") VALUES(?,?,?,?,?,?,?,?,?,?,?)");
    prepare(wdb.db, prune, "DELETE FROM zone_events WHERE stored < ?1");
    if (sqlite3_open_v2(where.c_str(), &rdb.db, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr) !=
        SQLITE_OK)
      fail(rdb.db, "cannot open for reading");
    sqlite3_busy_timeout(rdb.db, 2000);
    prepare(rdb.db, select,
            std::string("SELECT ") + kColumns +
                " FROM zone_events WHERE (?1 = '' OR tag = ?1) AND (?2 = '' OR zone = ?2) AND t >= ?3 AND t "
                "<= ?4 "
                "ORDER BY t, id LIMIT ?5");
  }

  bool step_done(sqlite3_stmt* s) {
    const int rc = sqlite3_step(s);
    sqlite3_reset(s);
    return rc == SQLITE_DONE;
  }

  bool write_one(const ZoneEvent& e, double stored) {
    sqlite3_stmt* s = insert.s;
    auto text = [&](int i, std::string_view v) {
      sqlite3_bind_text(s, i, v.data(), static_cast<int>(v.size()), SQLITE_STATIC);
    };
    text(1, e.tag);
    text(2, e.zone);
    text(3, zone_event_name(e.kind));
    if (e.reason.empty()) {
      sqlite3_bind_null(s, 4);
    } else {
      text(4, e.reason);
    }
    sqlite3_bind_double(s, 5, e.t);
    sqlite3_bind_double(s, 6, e.since);
    for (int k = 0; k < 3; ++k) sqlite3_bind_double(s, 7 + k, e.p[k]);
    sqlite3_bind_int(s, 10, e.floor);
    sqlite3_bind_double(s, 11, stored);
    const bool ok = step_done(s);
    sqlite3_clear_bindings(s);
    return ok;
  }

  void record_error(const std::string& what) {
    const std::string text = where + ": " + what + ": " + sqlite3_errmsg(wdb.db);
    std::lock_guard lk(m);
    ++counters.errors;
    counters.last_error = text;
  }

  void write(const std::vector<ZoneEvent>& batch) {
    const double stored = now();
    if (sqlite3_exec(wdb.db, "BEGIN", nullptr, nullptr, nullptr) != SQLITE_OK) return record_error("BEGIN");
    for (const ZoneEvent& e : batch) {
      if (!write_one(e, stored)) {
        record_error("INSERT");
        sqlite3_exec(wdb.db, "ROLLBACK", nullptr, nullptr, nullptr);
        return;
      }
    }
    if (sqlite3_exec(wdb.db, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) {
      record_error("COMMIT");
      if (!sqlite3_get_autocommit(wdb.db)) sqlite3_exec(wdb.db, "ROLLBACK", nullptr, nullptr, nullptr);
      return;
    }
    std::lock_guard lk(m);
    counters.committed += batch.size();
  }

  void prune_if_due() {
    if (retention <= 0.0) return;
    const double t = now();
    if (t - last_prune < 10.0) return;
    last_prune = t;
    sqlite3_bind_double(prune.s, 1, t - retention);
    if (!step_done(prune.s)) return record_error("retention DELETE");
    const auto n = static_cast<uint64_t>(sqlite3_changes(wdb.db));
    std::lock_guard lk(m);
    counters.pruned += n;
  }

  void run() {
    std::vector<ZoneEvent> batch;
    std::unique_lock lk(m);
    for (;;) {
      wake.wait_for(lk, std::chrono::seconds(1), [&] { return stop || !queue.empty(); });
      if (queue.empty() && stop) break;
      batch.assign(std::make_move_iterator(queue.begin()), std::make_move_iterator(queue.end()));
      queue.clear();
      lk.unlock();
      if (!batch.empty()) write(batch);
      prune_if_due();
      lk.lock();
      processed += batch.size();
      batch.clear();
      done.notify_all();
    }
  }
};

ZoneEventStore::ZoneEventStore(const std::filesystem::path& path, double retention,
                               std::function<double()> clock)
    : impl_(std::make_unique<Impl>()) {
  impl_->where = path.string();
  impl_->retention = retention;
  impl_->clock = std::move(clock);
  impl_->open();
  impl_->writer = std::thread([d = impl_.get()] { d->run(); });
}

ZoneEventStore::~ZoneEventStore() {
  {
    std::lock_guard lk(impl_->m);
    impl_->stop = true;
  }
  impl_->wake.notify_all();
  impl_->writer.join();
}

bool ZoneEventStore::push(const ZoneEvent& event) {
  Impl& d = *impl_;
  std::unique_lock lk(d.m);
  if (d.queue.size() >= kMaxQueue) {
    ++d.counters.shed;
    return false;
  }
  d.queue.push_back(event);
  ++d.accepted;
  ++d.counters.queued;
  lk.unlock();
  d.wake.notify_one();
  return true;
}

void ZoneEventStore::flush() {
  Impl& d = *impl_;
  std::unique_lock lk(d.m);
  const uint64_t target = d.accepted;
  d.wake.notify_one();
  d.done.wait(lk, [&] { return d.processed >= target; });
}

std::vector<StoredZoneEvent> ZoneEventStore::query(const ZoneEventQuery& q) const {
  const Impl& d = *impl_;
  std::lock_guard lk(d.read_mutex);
  sqlite3_stmt* s = d.select.s;
  struct Reset {
    sqlite3_stmt* s;
    ~Reset() {
      sqlite3_reset(s);
      sqlite3_clear_bindings(s);
    }
  } reset{s};
  sqlite3_bind_text(s, 1, q.tag.data(), static_cast<int>(q.tag.size()), SQLITE_TRANSIENT);
  sqlite3_bind_text(s, 2, q.zone.data(), static_cast<int>(q.zone.size()), SQLITE_TRANSIENT);
  sqlite3_bind_double(s, 3, q.since);
  sqlite3_bind_double(s, 4, q.until);
  sqlite3_bind_int64(s, 5, q.limit > 0 ? q.limit : -1);
  std::vector<StoredZoneEvent> out;
  int rc = SQLITE_DONE;
  while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
    StoredZoneEvent r;
    ZoneEvent& e = r.event;
    e.tag = column_text(s, 0);
    e.zone = column_text(s, 1);
    e.kind = kind_of(column_text(s, 2));
    e.reason = column_text(s, 3);
    e.t = column_double(s, 4);
    e.since = column_double(s, 5);
    e.p = Vec3(column_double(s, 6), column_double(s, 7), column_double(s, 8));
    e.floor = sqlite3_column_int(s, 9);
    r.stored = column_double(s, 10);
    out.push_back(std::move(r));
  }
  if (rc != SQLITE_DONE) throw HistoryError(d.where + ": zone events query: " + sqlite3_errmsg(d.rdb.db));
  return out;
}

ZoneEventCounters ZoneEventStore::counters() const {
  std::lock_guard lk(impl_->m);
  return impl_->counters;
}

}  // namespace rtls::serve
