#include "sqlite_rows.hpp"

#include <limits>

#include "rtls/core/fix.hpp"

namespace rtls::serve::detail {

double column_double(sqlite3_stmt* s, int i) {
  return sqlite3_column_type(s, i) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                  : sqlite3_column_double(s, i);
}

std::string column_text(sqlite3_stmt* s, int i) {
  const auto* p = sqlite3_column_text(s, i);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<size_t>(sqlite3_column_bytes(s, i)))
           : std::string();
}

std::vector<std::string> split_anchors(std::string_view text) {
  std::vector<std::string> out;
  if (text.empty()) return out;
  for (size_t start = 0;;) {
    const size_t bar = text.find('|', start);
    out.emplace_back(text.substr(start, bar - start));
    if (bar == std::string_view::npos) break;
    start = bar + 1;
  }
  return out;
}

StoredFix row_to_fix(sqlite3_stmt* s, const std::string& where) {
  StoredFix out;
  Fix& f = out.fix;
  f.tag = column_text(s, 0);
  f.t = column_double(s, 1);
  f.p = Vec3(column_double(s, 2), column_double(s, 3), column_double(s, 4));
  const double xx = column_double(s, 5), xy = column_double(s, 6), xz = column_double(s, 7);
  const double yy = column_double(s, 8), yz = column_double(s, 9), zz = column_double(s, 10);
  f.cov << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  out.floor = sqlite3_column_int(s, 11);
  const std::string method = column_text(s, 12);
  const auto m = method_from_name(method);
  if (!m) throw HistoryError(where + ": fix of tag '" + f.tag + "': unknown method '" + method + "'");
  f.method = *m;
  f.flags = static_cast<uint32_t>(sqlite3_column_int64(s, 13));
  f.n_meas = sqlite3_column_int(s, 14);
  f.residual = column_double(s, 15);
  f.iterations = sqlite3_column_int(s, 16);
  f.anchors = split_anchors(column_text(s, 17));
  out.stored = column_double(s, 18);
  return out;
}

}  // namespace rtls::serve::detail
