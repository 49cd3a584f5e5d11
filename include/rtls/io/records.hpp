// One measurement as read from a file: time, tag and the solver-level measurement with its anchor
// ids already resolved to indices into the AnchorSet the file was read against. Readers return
// these in file order; engine/epoch_grouping.hpp turns a time-ordered list of them into epochs.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "rtls/core/measurement.hpp"

namespace rtls::io {

struct MeasRecord {
  double t = 0.0;  ///< s
  std::string tag;
  AnyMeasurement meas;
  int line = 0;  ///< source line, so that later diagnostics can point at it (0 = not from a file)

  const RangeMeas* range() const { return std::get_if<RangeMeas>(&meas); }
  const TdoaMeas* tdoa() const { return std::get_if<TdoaMeas>(&meas); }
  const AoaMeas* aoa() const { return std::get_if<AoaMeas>(&meas); }
  const HeightMeas* height() const { return std::get_if<HeightMeas>(&meas); }
};

/// Where a streaming reader puts each accepted record, as soon as it is read.
using RecordSink = std::function<void(MeasRecord&&)>;

/// Merges record lists (e.g. a range file and an AoA file) into one list ordered by t. Stable:
/// records with equal t keep their order, earlier lists first.
std::vector<MeasRecord> merge_by_time(std::vector<std::vector<MeasRecord>> lists);

/// Counts of each kind in a list (for log lines and tests).
template <class>
using Counter = int;
struct RecordCounts : PerKind<Counter> {
  int total() const {
    int n = 0;
    for_each_kind(*this, [&](int c) { n += c; });
    return n;
  }
};
RecordCounts count_records(std::span<const MeasRecord> records);

}  // namespace rtls::io
