// Receive diagnostics files (docs/formats.md "Receive diagnostics"):
//   `t,tag,anchor,fp_power,rx_power[,fp_ampl1,fp_ampl2,fp_ampl3,cir_power,rxpacc,std_noise][,los,excess]`
// powers in dBm, raw DW1000 register values, and the simulator's truth labels (los 1/0, excess in m).
// One row per received frame; the rows of one frame share t and tag with its measurement.
#pragma once

#include <filesystem>
#include <ostream>
#include <span>
#include <vector>

#include "rtls/core/rx_diagnostics.hpp"
#include "rtls/io/csv.hpp"

namespace rtls::io {

/// t, tag, anchor, fp_power, rx_power required and finite; the others optional (absent or empty =
/// not given: NaN, los −1). los must be 0 or 1; a negative excess or rxpacc is kInvalidValue.
std::vector<RxDiagnostics> read_rx_diagnostics(CsvReader& reader);
std::vector<RxDiagnostics> read_rx_diagnostics(const std::filesystem::path& path, Diagnostics& diag);

/// Writes every column with round-trip precision; NaN / los −1 as empty fields.
void write_rx_diagnostics(std::ostream& out, std::span<const RxDiagnostics> rows);

}  // namespace rtls::io
