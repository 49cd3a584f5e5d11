#include "rtls/io/records.hpp"

#include <algorithm>
#include <iterator>

namespace rtls::io {

std::vector<MeasRecord> merge_by_time(std::vector<std::vector<MeasRecord>> lists) {
  std::vector<MeasRecord> out;
  size_t n = 0;
  for (const auto& l : lists) n += l.size();
  out.reserve(n);
  for (auto& l : lists) std::move(l.begin(), l.end(), std::back_inserter(out));
  std::stable_sort(out.begin(), out.end(),
                   [](const MeasRecord& a, const MeasRecord& b) { return a.t < b.t; });
  return out;
}

RecordCounts count_records(std::span<const MeasRecord> records) {
  RecordCounts c;
  for (const auto& r : records) {
    int kind = 0;
    for_each_kind(c, [&](int& n) { n += kind++ == static_cast<int>(r.meas.index()) ? 1 : 0; });
  }
  return c;
}

}  // namespace rtls::io
