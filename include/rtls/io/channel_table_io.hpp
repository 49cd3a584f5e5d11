// Labelled channel readings (docs/formats.md "Channel table"): one row per range with its DW1000
// diagnostics and, for training and scoring, its channel class. Two namings of the columns are read:
//   the Bielefeld table's
//   Dist,FP,FPAmp1,FPAmp2,FPAmp3,CIR,stdN,maxN,preamCnt[,RSS_CIR,RSS_FP,powerDiff],Label and ours
//   dist,fp_index,fp_ampl1,fp_ampl2,fp_ampl3,cir_power,std_noise,max_noise,rxpacc[,class]
// Register columns that are absent read as missing (a model that needs them rejects the row then);
// the derived levels in a file are ignored and recomputed (nlos/features.hpp), so that a table
// written with another constant A cannot slip in. Label is 1/2/3 (LOS/NLOS/MP); class is the name;
// los (the simulator's receive diagnostics, docs/formats.md) is 1 for LOS and 0 for NLOS, so a
// simulated diagnostics.csv is a binary channel table without a dist column; its `excess` (or an
// `error` column) is the range error a regression learns.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <span>
#include <vector>

#include "rtls/io/csv.hpp"
#include "rtls/nlos/channel_class.hpp"
#include "rtls/nlos/features.hpp"

namespace rtls::io {

struct ChannelRow {
  nlos::ChannelReading reading;
  std::optional<nlos::ChannelClass> label;  ///< absent if the file has no label column
  double error = kNaN;  ///< m, the range error (the simulator's `excess`), for range-error regression
  int line = 0;         ///< line in the file (1-based)
};

/// Every register value present must be finite and ≥ 0 (dist > 0, rxpacc > 0); a label outside
/// 1…3 or an unknown class name is kInvalidValue. Rows with problems are reported and skipped.
std::vector<ChannelRow> read_channel_table(CsvReader& reader);
std::vector<ChannelRow> read_channel_table(const std::filesystem::path& path, Diagnostics& diag);

/// Writes our naming, with the derived levels (A = 121.74) for reading by eye, and the given
/// classes (and probabilities, if any) after them.
void write_channel_table(std::ostream& out, std::span<const ChannelRow> rows,
                         std::span<const nlos::ChannelClass> classes = {},
                         std::span<const nlos::ClassProbabilities> probabilities = {}, int n_classes = 3);

}  // namespace rtls::io
