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
// Streaming (EpochGrouper with time_ordered): when the input is in time order across tags, as every
// writer and importer here writes it, an epoch is complete as soon as any later record is read, and
// it can be passed on once no record still to come can precede it; memory then holds only the
// epochs within one window, whatever the length of the file. The epochs and their order are the
// same as group_epochs gives. A record out of that order is still grouped (kOutOfOrder warning), but
// its epoch may then come out late.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rtls/core/measurement.hpp"
#include "rtls/io/diagnostics.hpp"
#include "rtls/io/records.hpp"

namespace rtls::engine {

enum class EpochTime : uint8_t { kMean, kLast };

struct GroupingOptions {
  double window = 0.0;  ///< s; 0 = group exactly equal times
  EpochTime time = EpochTime::kMean;
  bool time_ordered = false;  ///< EpochGrouper: the input is in time order across tags (streaming)
};

/// Records in, epochs out, one record at a time (records in time order per tag). Epochs go to the
/// sink ordered by t (ties: by their first record); without options.time_ordered all of them at
/// finish(), with it as soon as the order is certain.
class EpochGrouper {
 public:
  using Sink = std::function<void(Epoch&&)>;

  /// `source`: the file the records come from, named in diagnostics.
  EpochGrouper(io::Diagnostics& diag, const GroupingOptions& options, Sink sink, std::string source = {});
  void add(const io::MeasRecord& record);
  /// The end of the input: every epoch still held goes to the sink.
  void finish();

  /// Records in open epochs plus epochs complete but not yet passed on (what memory holds).
  size_t held() const;

 private:
  struct Pending {
    std::vector<io::MeasRecord> records;
    std::vector<size_t> ordinals;  ///< of the records, in input order (ties of equal times)
    double t_first = 0.0;
    double t_last = 0.0;
    size_t first = 0;     ///< ordinal of the first record
    bool warned = false;  ///< a kOutOfOrder warning was given for this tag
  };
  struct Closed {
    Epoch epoch;
    size_t first = 0;
    bool operator>(const Closed& o) const {
      return epoch.t > o.epoch.t || (epoch.t == o.epoch.t && first > o.first);
    }
  };

  void close(Pending& p);
  void close_complete();
  void release(double horizon, bool all = false);

  io::Diagnostics& diag_;
  GroupingOptions options_;
  Sink sink_;
  std::string source_;
  std::unordered_map<std::string, Pending> open_;
  std::vector<std::string> tag_order_;                         // closing order at the end: not by hash
  std::map<std::pair<double, size_t>, std::string> by_first_;  // open epochs (streaming)
  std::vector<Closed> closed_;                                 // a min-heap on (t, first)
  size_t ordinal_ = 0;
  size_t held_records_ = 0;
  double latest_ = -std::numeric_limits<double>::infinity();
};

/// records must be in time order per tag (as the readers and io::merge_by_time give them); a
/// record earlier than its tag's open epoch just closes that epoch.
std::vector<Epoch> group_epochs(std::span<const io::MeasRecord> records, io::Diagnostics& diag,
                                const GroupingOptions& options = {});

}  // namespace rtls::engine
