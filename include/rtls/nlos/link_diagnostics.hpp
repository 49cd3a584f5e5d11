// The registers of a logged reception (core/rx_diagnostics.hpp RxDiagnostics: the simulator's
// diagnostics.csv, a radio's log) as the live ingest carries them per anchor link (LinkDiagnostics).
#pragma once

#include "rtls/core/rx_diagnostics.hpp"

namespace rtls::nlos {

/// The radio registers of `d` for the link to anchor index `anchor` (the derived power levels and the
/// truth labels are not registers and stay behind).
LinkDiagnostics link_diagnostics(const RxDiagnostics& d, int anchor);

}  // namespace rtls::nlos
