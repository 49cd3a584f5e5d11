#include "rtls/ranging/tdoa_pipeline.hpp"

#include <stdexcept>

namespace rtls::ranging {

std::vector<double> sync_flight_times(const AnchorSet& anchors, int reference, double c) {
  std::vector<double> tof(static_cast<size_t>(anchors.size()), 0.0);
  if (reference < 0 || reference >= anchors.size()) return tof;
  for (int i = 0; i < anchors.size(); ++i)
    tof[static_cast<size_t>(i)] = (anchors.position(i) - anchors.position(reference)).norm() / c;
  return tof;
}

TdoaPipeline::TdoaPipeline(const AnchorSet& anchors, const TdoaPipelineOptions& options)
    : anchors_(anchors),
      options_(options),
      unwrap_(static_cast<size_t>(anchors.size())),
      base_(static_cast<size_t>(anchors.size()), 0),
      has_base_(static_cast<size_t>(anchors.size()), false),
      sync_(options.reference, sync_flight_times(anchors, options.reference, options.speed_of_light),
            options.wireless),
      assembler_(options.assembly),
      gate_(options.gate) {
  if (options.reference < 0 || options.reference >= anchors.size())
    throw std::invalid_argument("TdoaPipeline: reference anchor index out of range");
}

double TdoaPipeline::local_seconds(int anchor, int64_t unwrapped) const {
  const size_t clock = options_.sync == SyncMode::kWired ? 0 : static_cast<size_t>(anchor);
  return ticks_to_seconds(unwrapped - base_[clock]);
}

double TdoaPipeline::to_local(int anchor, uint64_t raw) {
  // Wired: every anchor reads the one common clock, so all share one unwrapper and base (slot 0).
  const size_t clock = options_.sync == SyncMode::kWired ? 0 : static_cast<size_t>(anchor);
  const int64_t u = unwrap_[clock].unwrap(raw);
  if (!has_base_[clock]) {
    has_base_[clock] = true;
    base_[clock] = u;
  }
  return ticks_to_seconds(u - base_[clock]);
}

std::optional<Arrival> TdoaPipeline::convert(const RawArrival& e) {
  const int n = anchors_.size();
  if (e.anchor < 0 || e.anchor >= n || e.source < 0 || !is_dw_timestamp(e.rx) ||
      (e.kind == RawArrival::Kind::kSync && (e.source >= n || !is_dw_timestamp(e.tx)))) {
    ++stats_.invalid;
    return std::nullopt;
  }
  if (e.kind == RawArrival::Kind::kSync) {
    if (options_.sync == SyncMode::kWired) return std::nullopt;
    if (e.source != options_.reference) {
      ++stats_.foreign_sync;
      return std::nullopt;
    }
    const double rx = to_local(e.anchor, e.rx) - anchors_[e.anchor].antenna_delay;
    const double tx = to_local(e.source, e.tx) + anchors_[e.source].antenna_delay;
    sync_.on_sync(e.anchor, rx, tx);
    return std::nullopt;
  }
  const double local = to_local(e.anchor, e.rx) - anchors_[e.anchor].antenna_delay;
  double t = local;
  if (options_.sync == SyncMode::kWireless) {
    const std::optional<double> tau = sync_.to_reference(e.anchor, local);
    if (!tau) return std::nullopt;
    t = *tau;
  }
  return Arrival{e.source, e.seq, e.anchor, t};
}

bool TdoaPipeline::finish_blink(const AssembledBlink& b, TdoaBlink& out) {
  BlinkTdoaOptions o;
  o.reference = options_.reference;
  o.fallback_to_earliest = options_.fallback_reference;
  o.speed_of_light = options_.speed_of_light;
  o.sigma = options_.tdoa_sigma;
  std::array<TdoaMeas, kMaxBlinkArrivals - 1> all{};
  const BlinkTdoa r = blink_to_tdoa(b, o, all);
  if (r.reference < 0) {
    ++stats_.no_reference;
    return false;
  }
  if (r.fallback) ++stats_.fallback_reference;
  out.tag = b.tag;
  out.seq = b.seq;
  out.t = b.t_first;
  out.reference = r.reference;
  out.fallback = r.fallback;
  out.count = 0;
  for (int i = 0; i < r.count; ++i)
    if (gate_.check(anchors_, all[static_cast<size_t>(i)]) == TdoaGateResult::kPass)
      out.tdoas[static_cast<size_t>(out.count++)] = all[static_cast<size_t>(i)];
  if (out.count == 0) {
    ++stats_.emptied_by_gate;
    return false;
  }
  ++stats_.blinks_out;
  stats_.tdoas_out += static_cast<uint64_t>(out.count);
  return true;
}

}  // namespace rtls::ranging
