// Raw arrival and sync timestamps → TDOA blinks: the whole infrastructure-TDOA chain of this layer.
//
//   raw 40-bit stamps ──unwrap per clock──► local seconds ──antenna delay──► sync (wireless Kalman or
//   wired common clock) ──► reference time ──► BlinkAssembler ──► differences against the reference
//   anchor ──► TdoaGate ──► TdoaBlink
//
// Every reception stamp has the receiving anchor's antenna_delay subtracted (for wired sync: antenna
// plus cable delay); a sync packet's TX stamp has the reference's delay added. Wireless sync accepts
// packets from the configured reference only (no multi-hop); packets from any other source are counted
// and skipped. No allocation per event.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/ranging/blink_assembly.hpp"
#include "rtls/ranging/blink_tdoa.hpp"
#include "rtls/ranging/dw1000_time.hpp"
#include "rtls/ranging/tdoa_gate.hpp"
#include "rtls/ranging/wireless_sync.hpp"

namespace rtls::ranging {

enum class SyncMode : uint8_t {
  kWireless,  ///< per-anchor clocks, synchronised by the reference's sync packets
  kWired,     ///< one common clock (fibre/cable distributed); sync packets are ignored
};

struct RawArrival {
  enum class Kind : uint8_t { kBlink, kSync };
  Kind kind = Kind::kBlink;
  int anchor = -1;   ///< receiving anchor (index)
  int source = -1;   ///< blink: tag index; sync: sending (reference) anchor index
  uint32_t seq = 0;  ///< blink or sync sequence number
  uint64_t rx = 0;   ///< 40-bit RX stamp of the receiving anchor
  uint64_t tx = 0;   ///< sync only: 40-bit TX stamp of the sender
};

struct TdoaPipelineOptions {
  SyncMode sync = SyncMode::kWireless;
  int reference = 0;  ///< reference anchor: timebase of wireless sync and TDOA reference
  double speed_of_light = kSpeedOfLightVacuum;
  WirelessSyncOptions wireless;
  BlinkAssemblyOptions assembly;
  bool fallback_reference = true;  ///< use the earliest arrival when the reference missed a blink
  double tdoa_sigma = 0.0;         ///< m, written into each difference (0 = solver default)
  TdoaGateOptions gate;
};

struct TdoaBlink {
  int tag = -1;
  uint32_t seq = 0;
  double t = 0.0;  ///< s, earliest arrival on the reference timebase (since the first stamp)
  int reference = -1;
  bool fallback = false;
  int count = 0;
  std::array<TdoaMeas, kMaxBlinkArrivals - 1> tdoas{};
};

struct TdoaPipelineStats {
  uint64_t events = 0;
  uint64_t invalid = 0;       ///< anchor / source out of range
  uint64_t foreign_sync = 0;  ///< sync from an anchor that is not the reference
  uint64_t no_reference = 0;  ///< blinks without the reference anchor (fallback off)
  uint64_t fallback_reference = 0;
  uint64_t emptied_by_gate = 0;  ///< blinks whose every difference failed the gate
  uint64_t blinks_out = 0;
  uint64_t tdoas_out = 0;
};

class TdoaPipeline {
 public:
  /// `anchors` must outlive the pipeline (positions and delays are read per event). Throws
  /// std::invalid_argument if the reference is not an anchor index.
  TdoaPipeline(const AnchorSet& anchors, const TdoaPipelineOptions& options);

  /// Processes one event; `sink(const TdoaBlink&)` is called for every blink completed by it.
  template <typename Sink>
  void push(const RawArrival& event, Sink&& sink) {
    ++stats_.events;
    const std::optional<Arrival> a = convert(event);
    if (!a) return;
    assembler_.add(*a, [&](const AssembledBlink& b) { emit(b, sink); });
  }
  /// Closes every open blink (end of input).
  template <typename Sink>
  void finish(Sink&& sink) {
    assembler_.flush([&](const AssembledBlink& b) { emit(b, sink); });
  }

  const TdoaPipelineStats& stats() const { return stats_; }
  const AssemblyStats& assembly_stats() const { return assembler_.stats(); }
  const WirelessSyncStats& sync_stats() const { return sync_.stats(); }
  const TdoaGateStats& gate_stats() const { return gate_.stats(); }
  const WirelessSync& sync() const { return sync_; }
  /// Latest arrival time seen, s on the reference timebase (for SyncHealth::age at the end of a log).
  double now() const { return assembler_.now(); }
  /// Local seconds of anchor i's clock for a raw stamp (what the sync filter sees); for tests.
  double local_seconds(int anchor, int64_t unwrapped) const;

 private:
  std::optional<Arrival> convert(const RawArrival& e);
  template <typename Sink>
  void emit(const AssembledBlink& b, Sink& sink) {
    TdoaBlink out;
    if (finish_blink(b, out)) sink(static_cast<const TdoaBlink&>(out));
  }
  bool finish_blink(const AssembledBlink& b, TdoaBlink& out);
  double to_local(int clock, uint64_t raw);

  const AnchorSet& anchors_;
  TdoaPipelineOptions options_;
  std::vector<Unwrapper> unwrap_;
  std::vector<int64_t> base_;
  std::vector<bool> has_base_;
  WirelessSync sync_;
  BlinkAssembler assembler_;
  TdoaGate gate_;
  TdoaPipelineStats stats_;
};

/// Seconds of flight from the reference anchor to every anchor (the sync packets' path).
std::vector<double> sync_flight_times(const AnchorSet& anchors, int reference, double speed_of_light);

}  // namespace rtls::ranging
