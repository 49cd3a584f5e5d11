// Checks shared by the JSON and binary decoders (private to the serve layer): one set of rules for the
// values of a decoded epoch, so that both encodings reject exactly the same messages.
#pragma once

#include <string>
#include <string_view>

#include "rtls/core/measurement.hpp"
#include "rtls/serve/wire.hpp"

namespace rtls::serve::detail {

/// Longest tag id on the wire (the binary length byte).
inline constexpr size_t kMaxTagBytes = 255;

/// kOk, or kInvalidValue with `error` naming the field. Rules (docs/formats.md §Ingest): finite t,
/// a tag of 1…255 bytes of valid UTF-8 without control characters, at most kMaxEpochMeasurements
/// measurements, finite values, sigma finite and ≥ 0, weight finite and > 0, quality finite or absent, a TDOA
/// pair of two different anchors, azimuth in [−2π, 2π], elevation in [0, π]; diagnostics (at most one
/// per anchor) with registers absent (NaN) or in their range (kLinkDiagnosticsFieldTable). `single`: the
/// message was one measurement, so fields are named without the array path.
WireStatus validate_epoch(const Epoch& epoch, bool single, std::string& error);

/// Appends the decoder's error text to the counts' first error (only the first one is kept).
void count_rejection(DecodeCounts& counts, WireStatus status, std::string_view where, std::string_view error);

}  // namespace rtls::serve::detail
