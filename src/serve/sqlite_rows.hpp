// Owning and reading rows of the server's SQLite files (history, zone events, export): one definition of how
// a stored fix reads back, shared by the writer's own reads and the read-only exporter.
#pragma once

#include <sqlite3.h>

#include <string>
#include <string_view>
#include <vector>

#include "rtls/serve/history.hpp"

namespace rtls::serve::detail {

/// The fixes table's schema (PRAGMA user_version): History writes it, the exporter refuses a newer one.
inline constexpr int kHistorySchemaVersion = 1;

/// Owners of a connection and a prepared statement (closed / finalised with their owner).
struct Db {
  sqlite3* db = nullptr;
  Db() = default;
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  ~Db() { sqlite3_close_v2(db); }
};
struct Stmt {
  sqlite3_stmt* s = nullptr;
  Stmt() = default;
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  ~Stmt() { sqlite3_finalize(s); }
};

/// SQLite stores NaN as NULL (sqlite3_bind_double), so NULL reads back as NaN: the round trip is exact.
double column_double(sqlite3_stmt* s, int i);
std::string column_text(sqlite3_stmt* s, int i);
/// "A1|A2" → {"A1", "A2"}; "" → {} (the history keeps a fix's anchors in one column).
std::vector<std::string> split_anchors(std::string_view text);
/// One row of the fixes table in its column order (tag, t, x, y, z, cov×6, floor, method, flags,
/// n_meas, residual, iterations, anchors, stored). HistoryError naming `where` for an unknown method.
StoredFix row_to_fix(sqlite3_stmt* s, const std::string& where);

}  // namespace rtls::serve::detail
