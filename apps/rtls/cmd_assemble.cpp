// rtls assemble: raw arrival-time and sync logs → synchronised, assembled, gated TDOA (`tdoa` file).
#include <fmt/format.h>

#include "cli_common.hpp"
#include "commands.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/arrival_log_io.hpp"
#include "rtls/io/measurements_io.hpp"

namespace rtls::cli {
namespace {

struct AssembleArgs {
  std::string arrivals, anchors, reference, out, sync = "wireless";
  double window = 1e-3, hold = 0.0, max_sync_age = 0.4, sync_sigma = 100e-12, sigma = 0.0;
  int min_anchors = 3;
  bool no_fallback = false, no_geometry_gate = false, air = false, strict = false;
};

int run(const AssembleArgs& a) {
  io::Diagnostics diag = make_diagnostics(a.strict);
  const AnchorSet anchors = io::read_anchors(a.anchors, diag);
  ranging::TdoaPipelineOptions o;
  if (a.sync == "wireless")
    o.sync = ranging::SyncMode::kWireless;
  else if (a.sync == "wired")
    o.sync = ranging::SyncMode::kWired;
  else
    throw std::runtime_error("--sync must be wireless or wired");
  const auto ref = anchors.find(a.reference);
  if (!ref) throw std::runtime_error("--reference: no anchor '" + a.reference + "' in " + a.anchors);
  if (!(a.window > 0) || a.hold < 0 || a.min_anchors < 2 || !(a.max_sync_age > 0) || !(a.sync_sigma > 0))
    throw std::runtime_error(
        "need --window > 0, --hold ≥ 0, --min-anchors ≥ 2, --max-sync-age > 0, --sync-sigma > 0");
  o.reference = *ref;
  o.speed_of_light = a.air ? kSpeedOfLightAir : kSpeedOfLightVacuum;
  o.assembly.window = a.window;
  o.assembly.hold = a.hold;
  o.assembly.min_anchors = a.min_anchors;
  o.wireless.max_age = a.max_sync_age;
  o.wireless.measurement_sigma = a.sync_sigma;
  o.fallback_reference = !a.no_fallback;
  o.gate.geometry_gate = !a.no_geometry_gate;
  o.tdoa_sigma = a.sigma;
  const io::ArrivalLog log = io::read_arrival_log(a.arrivals, anchors, diag);
  const io::AssembleResult r = io::assemble_tdoa(log, anchors, o);
  Output out(a.out);
  io::write_tdoas(out.stream(), r.records, anchors);
  fmt::print(stderr, "{}: {} events ({}) → {} blinks, {} TDOAs\n", a.arrivals, log.events.size(),
             diag.summary(), r.pipeline.blinks_out, r.records.size());
  fmt::print(stderr,
             "assembly: {} duplicates, {} late, {} outside window, {} too few anchors, {} evicted; "
             "sync: {} packets ({} rejected, {} foreign), {} arrivals rejected as stale; "
             "gate: {} beyond baseline, {} poor geometry; {} reference fallbacks, {} without reference\n",
             r.assembly.duplicates, r.assembly.late, r.assembly.outside_window, r.assembly.too_few_anchors,
             r.assembly.evicted, r.sync.syncs, r.sync.syncs_rejected, r.pipeline.foreign_sync,
             r.sync.arrivals_stale, r.gate.exceeds_baseline, r.gate.poor_geometry,
             r.pipeline.fallback_reference, r.pipeline.no_reference);
  if (o.sync == ranging::SyncMode::kWireless)
    for (int i = 0; i < anchors.size(); ++i) {
      if (i == o.reference) continue;
      const ranging::SyncHealth& h = r.health[static_cast<size_t>(i)];
      fmt::print(stderr,
                 "sync {}: {}, {} updates, {} rejected, {} restarts, age {:.3f} s, residual rms {:.1f} ps, "
                 "drift {:+.3f} ppm\n",
                 anchors[i].id, h.usable ? "usable" : "STALE", h.updates, h.rejected, h.restarts, h.age,
                 h.residual_rms * 1e12, h.drift * 1e6);
    }
  return 0;
}

}  // namespace

void register_assemble(CLI::App& app) {
  auto a = std::make_shared<AssembleArgs>();
  auto* s = app.add_subcommand("assemble", "Raw arrival/sync logs → synchronised, assembled TDOA");
  s->add_option("--arrivals", a->arrivals, "Raw arrival log (docs/formats.md)")->required();
  s->add_option("--anchors", a->anchors, "Anchors CSV (`delay` = receive delay, s)")->required();
  s->add_option("--reference", a->reference, "Reference anchor id (sync master and TDOA reference)")
      ->required();
  s->add_option("--out", a->out, "Output tdoa CSV (default stdout)");
  s->add_option("--sync", a->sync, "wireless (sync packets) or wired (one common clock)");
  s->add_option("--window", a->window, "Assembly window, s (default 1e-3)");
  s->add_option("--hold", a->hold, "Extra wait for out-of-order delivery, s (default 0)");
  s->add_option("--min-anchors", a->min_anchors, "Fewest arrivals per blink (default 3)");
  s->add_option("--max-sync-age", a->max_sync_age,
                "Sync older than this makes an anchor stale, s (default 0.4)");
  s->add_option("--sync-sigma", a->sync_sigma, "1σ of a sync reception stamp, s (default 1e-10)");
  s->add_option("--sigma", a->sigma, "1σ written into each TDOA, m (default 0 = solver default)");
  s->add_flag("--no-fallback", a->no_fallback, "Drop blinks the reference missed instead of re-referencing");
  s->add_flag("--no-geometry-gate", a->no_geometry_gate, "Only the |ddiff| < baseline check");
  s->add_flag("--air", a->air, "Use c in air");
  s->add_flag("--strict", a->strict, "Stop at the first bad record");
  s->callback([a] { exit_code() = run(*a); });
}

}  // namespace rtls::cli
