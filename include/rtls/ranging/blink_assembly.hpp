// Blink assembly for infrastructure TDOA: the anchors' reception times of one tag blink, keyed by
// (tag, sequence number), are collected within a window and handed on as one AssembledBlink.
//
// Times are on the common (synchronised) timebase, seconds. The stream's clock is the latest arrival
// time seen: a blink closes when that clock passes its earliest arrival + window + hold (hold is slack
// for out-of-order delivery from the network). Handled and counted:
//   duplicate   the same anchor reported twice for one blink (the first report is kept);
//   late        an arrival for a blink that has already closed, or older than window + hold;
//   outside     an arrival whose time is farther than `window` from its blink's earliest arrival
//               (a sequence-number wrap collision or a bad timestamp);
//   too few     a blink that closes with fewer than min_anchors arrivals (not emitted);
//   overflow    more than kMaxBlinkArrivals anchors for one blink (extra arrivals dropped);
//   evicted     all `capacity` slots in use: the oldest open blink is closed early.
// No allocation after construction: open blinks and recently closed keys live in fixed arrays.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rtls::ranging {

inline constexpr int kMaxBlinkArrivals = 16;

struct Arrival {
  int tag = -1;
  uint32_t seq = 0;
  int anchor = -1;
  double t = 0.0;  ///< s, reception time on the common timebase
};

struct AssembledBlink {
  int tag = -1;
  uint32_t seq = 0;
  double t_first = 0.0;  ///< s, earliest arrival
  int count = 0;
  std::array<int, kMaxBlinkArrivals> anchors{};
  std::array<double, kMaxBlinkArrivals> times{};

  /// Index within the blink of the anchor's arrival, −1 if it did not receive the blink.
  int find(int anchor) const {
    for (int i = 0; i < count; ++i)
      if (anchors[static_cast<size_t>(i)] == anchor) return i;
    return -1;
  }
};

struct BlinkAssemblyOptions {
  double window = 1e-3;  ///< s; real arrivals of one blink differ by < baseline / c (≈ 0.3 µs per 100 m)
  double hold = 0.0;     ///< s, extra wait for out-of-order delivery
  int min_anchors = 3;
  int capacity = 64;  ///< blinks open at once
  int recent = 256;   ///< closed blinks remembered to recognise late arrivals
};

struct AssemblyStats {
  uint64_t arrivals = 0;
  uint64_t emitted = 0;
  uint64_t duplicates = 0;
  uint64_t late = 0;
  uint64_t outside_window = 0;
  uint64_t too_few_anchors = 0;
  uint64_t overflow = 0;
  uint64_t evicted = 0;
  uint64_t invalid = 0;  ///< negative tag / anchor or non-finite time
};

class BlinkAssembler {
 public:
  explicit BlinkAssembler(const BlinkAssemblyOptions& options = {});

  /// Adds one arrival and closes every blink that has expired at the new stream time; `sink` is
  /// called with each emitted `const AssembledBlink&`, in order of their earliest arrival.
  template <typename Sink>
  void add(const Arrival& arrival, Sink&& sink) {
    if (!insert(arrival)) {  // every slot holds an open blink: close the oldest early
      ++stats_.evicted;
      close(oldest_open(), sink);
      insert(arrival);
    }
    expire(now_, sink);
  }
  /// Closes the blinks that have expired at stream time `now` (e.g. on a timer).
  template <typename Sink>
  void advance(double now, Sink&& sink) {
    if (now > now_) now_ = now;
    expire(now_, sink);
  }
  /// Closes every open blink (end of input).
  template <typename Sink>
  void flush(Sink&& sink) {
    while (true) {
      const int i = oldest_open();
      if (i < 0) break;
      close(i, sink);
    }
  }

  const AssemblyStats& stats() const { return stats_; }
  int open_blinks() const;
  double now() const { return now_; }
  const BlinkAssemblyOptions& options() const { return options_; }

 private:
  struct Slot {
    bool open = false;
    AssembledBlink blink;
  };
  struct Closed {
    int tag = -1;
    uint32_t seq = 0;
    double t_first = 0.0;
  };

  /// False (nothing changed) if the arrival needs a new slot and none is free.
  bool insert(const Arrival& arrival);
  int oldest_open() const;
  bool recently_closed(const Arrival& a) const;
  void remember(const AssembledBlink& b);

  template <typename Sink>
  void close(int index, Sink& sink) {
    Slot& s = slots_[static_cast<size_t>(index)];
    s.open = false;
    remember(s.blink);
    if (s.blink.count >= options_.min_anchors) {
      ++stats_.emitted;
      sink(static_cast<const AssembledBlink&>(s.blink));
    } else {
      ++stats_.too_few_anchors;
    }
  }
  template <typename Sink>
  void expire(double now, Sink& sink) {
    const double limit = options_.window + options_.hold;
    while (true) {
      const int i = oldest_open();
      if (i < 0 || now - slots_[static_cast<size_t>(i)].blink.t_first <= limit) break;
      close(i, sink);
    }
  }

  BlinkAssemblyOptions options_;
  std::vector<Slot> slots_;
  std::vector<Closed> closed_;
  size_t closed_next_ = 0;
  double now_ = -1e300;
  AssemblyStats stats_;
};

}  // namespace rtls::ranging
