// Grouping measurement records into epochs: the measurements of one tag that make one fix. Files
// hold one record per line; a ranging round / blink / TDOA burst is recognised here by time.
//   window = 0: records of a tag with exactly the same t form one epoch (the native and Bielefeld
//               formats write every measurement of a round with the round's t).
//   window W > 0: a tag's epoch starts at its first record; a record with t − t_first > W starts
//               the next one (for streams like UTIL TDOA2 where every record has its own t).
// Tags are grouped independently (their records interleave). An epoch's t is the mean of its
// records' times by default (for a moving tag the least-squares fix of measurements spread over the
// window matches the position at their mean time), or the last one (the time the fix could be
// made in real time). Epochs come out ordered by t (ties: by their first record).
// An epoch never holds more than kMaxMeasurements: a larger group is split into the fewest
// near-equal consecutive parts, each its own epoch, and a kEpochSplit warning is reported. Nothing
// is dropped.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rtls/core/measurement.hpp"
#include "rtls/io/diagnostics.hpp"
#include "rtls/io/records.hpp"

namespace rtls::engine {

enum class EpochTime : uint8_t { kMean, kLast };

struct GroupingOptions {
  double window = 0.0;  ///< s; 0 = group exactly equal times
  EpochTime time = EpochTime::kMean;
};

/// records must be in time order per tag (as the readers and io::merge_by_time give them); a
/// record earlier than its tag's open epoch just closes that epoch.
std::vector<Epoch> group_epochs(std::span<const io::MeasRecord> records, io::Diagnostics& diag,
                                const GroupingOptions& options = {});

}  // namespace rtls::engine
