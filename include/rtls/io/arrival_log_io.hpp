// Raw arrival-time / sync logs for infrastructure TDOA (docs/formats.md, "Raw arrival log"):
//   kind,anchor,source,seq,rx[,tx]
//   kind = blink: `anchor` received blink `seq` of tag `source` at its local stamp `rx`;
//   kind = sync:  `anchor` received sync packet `seq` of anchor `source` at `rx`; `tx` is the sender's
//                 TX stamp carried in the packet.
// Stamps are 40-bit device ticks of the receiving (rx) or sending (tx) anchor's own clock. Rows are in
// the order the server received them, which need not be time order (out-of-order delivery is normal).
// assemble_tdoa() runs the rows through ranging::TdoaPipeline and returns `tdoa` records.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/io/csv.hpp"
#include "rtls/io/records.hpp"
#include "rtls/ranging/tdoa_pipeline.hpp"

namespace rtls::io {

struct ArrivalLog {
  std::vector<ranging::RawArrival> events;  ///< blink sources are indices into `tags`
  std::vector<int> lines;                   ///< source line of each event
  std::vector<std::string> tags;            ///< tag ids in order of first appearance
};

ArrivalLog read_arrival_log(CsvReader& reader, const AnchorSet& anchors);
ArrivalLog read_arrival_log(const std::filesystem::path& path, const AnchorSet& anchors, Diagnostics& diag);

/// TDOA records (t = the blink's earliest arrival on the reference timebase, s since the first stamp).
struct AssembleResult {
  std::vector<MeasRecord> records;
  ranging::TdoaPipelineStats pipeline;
  ranging::AssemblyStats assembly;
  ranging::WirelessSyncStats sync;
  ranging::TdoaGateStats gate;
  std::vector<ranging::SyncHealth> health;  ///< per anchor at the end of the log (wireless sync)
};
AssembleResult assemble_tdoa(const ArrivalLog& log, const AnchorSet& anchors,
                             const ranging::TdoaPipelineOptions& options);

}  // namespace rtls::io
