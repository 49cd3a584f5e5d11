// Raw TWR timestamp logs → range records (docs/formats.md, "Raw TWR log"):
//   t,tag,anchor,poll_tx,poll_rx,resp_tx,resp_rx[,final_tx,final_rx][,method]
// One row per exchange; the tag is the initiator A, the anchor the responder B. Timestamps are 40-bit
// device ticks (ranging/dw1000_time.hpp); A stamps poll_tx, resp_rx, final_tx; B stamps poll_rx,
// resp_tx, final_rx. The method column (ss|sds|altds|ads) overrides the default per row. The anchor's
// antenna delay comes from the anchor file's `delay` column, the tag's from the options.
#pragma once

#include <filesystem>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/io/csv.hpp"
#include "rtls/io/records.hpp"
#include "rtls/ranging/twr_intervals.hpp"
#include "rtls/ranging/twr_range.hpp"
#include "rtls/ranging/twr_timestamps.hpp"

namespace rtls::io {

struct TwrLogOptions {
  ranging::TwrMethod method = ranging::TwrMethod::kAltDs;  ///< rows without a method field
  ranging::AntennaDelays tag_delays;                       ///< initiator delays, s
  ranging::TwrRangeOptions range;                          ///< speed of light and plausibility bounds
  double sigma = 0.0;                                      ///< m, written into each range (0 = default)
};

/// A row whose exchange fails the range checks (ranging/twr_range.hpp) is an `invalid value` error.
std::vector<MeasRecord> read_twr_log(CsvReader& reader, const AnchorSet& anchors,
                                     const TwrLogOptions& options);
std::vector<MeasRecord> read_twr_log(const std::filesystem::path& path, const AnchorSet& anchors,
                                     const TwrLogOptions& options, Diagnostics& diag);

}  // namespace rtls::io
