// Ingest wire formats: what anchors, gateways and `rtls loadgen` send to `rtls serve` over UDP, MQTT
// or POST /api/ingest. Two encodings of the same message (docs/formats.md §Ingest):
//   JSON lines  one message per line; a message is one measurement of one tag, or a whole epoch
//               (all measurements of one blink / ranging round) when it carries arrays
//   binary      a datagram of little-endian records, many epochs per datagram (the hot path)
// Decoders never throw and never crash on hostile input: every rejected message is counted by kind
// with the first error text kept (it names the line / byte offset and the field), and decoding goes
// on with the next message. Anchors are named by id in JSON and by their index in the site's anchor
// table (the order of GET /api/anchors) in binary.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"

namespace rtls::serve {

/// One decoded message. complete = the message holds the tag's whole epoch, so it is solved at once;
/// otherwise its measurement(s) go through epoch assembly (engine/live_assembler.hpp).
struct WireMessage {
  Epoch epoch;
  bool complete = false;
};

enum class WireStatus : uint8_t {
  kOk,
  kMalformed,      ///< not parseable: bad JSON, truncated record, bad magic/version
  kUnknownAnchor,  ///< an anchor id / index the site does not have
  kInvalidValue,   ///< NaN/inf, negative sigma, empty tag, out-of-range angle, too many measurements
  kTooLarge,       ///< a line or datagram above the size limit
};
const char* wire_status_name(WireStatus s);

struct DecodeCounts {
  uint64_t messages = 0;  ///< decoded and handed to the sink
  uint64_t malformed = 0, unknown_anchor = 0, invalid = 0, too_large = 0;
  std::string first_error;  ///< e.g. "line 3: field 'range': expected a number"
  std::string last_error;   ///< the latest rejection's text (first_error never changes once set)
  uint64_t rejected() const { return malformed + unknown_anchor + invalid + too_large; }
  void add(const DecodeCounts& o);
};

inline constexpr size_t kMaxJsonLine = 64 * 1024;               ///< bytes
inline constexpr size_t kMaxDatagram = 65507;                   ///< bytes, the UDP payload limit
inline constexpr int kMaxEpochMeasurements = kMaxMeasurements;  ///< per message (the solvers' bound)

/// Sink for decoded messages; the message is reused by the decoder after the call returns.
using WireSink = void (*)(void* context, WireMessage& message);

/// One JSON message (one line, without the newline). On failure `error` says which field is wrong.
WireStatus decode_json_message(std::string_view line, const AnchorSet& anchors, WireMessage& out,
                               std::string& error);
/// Every line of a text (UDP datagram, MQTT payload, HTTP body); blank lines are skipped.
void decode_json_lines(std::string_view text, const AnchorSet& anchors, WireSink sink, void* context,
                       DecodeCounts& counts);
/// One binary datagram of any number of epochs.
void decode_binary(std::span<const uint8_t> datagram, const AnchorSet& anchors, WireSink sink, void* context,
                   DecodeCounts& counts);

/// Encoders (the load generator, tests, replay). JSON: one line without newline.
std::string encode_json(const Epoch& epoch, bool complete, const AnchorSet& anchors);
/// Appends one epoch record; start a datagram with begin_binary and finish it with end_binary (which
/// writes the record count into the header). Returns false (and appends nothing) if the record would
/// not fit into max_size bytes, or if the epoch holds a kind that format version 1 does not carry (it
/// carries ranges, TDOAs and AoAs; JSON carries every kind).
void begin_binary(std::vector<uint8_t>& buffer);
bool append_binary(std::vector<uint8_t>& buffer, const Epoch& epoch, bool complete,
                   size_t max_size = kMaxDatagram);
void end_binary(std::vector<uint8_t>& buffer);
/// Whether a datagram starts with the binary format's magic ('RTLW').
bool is_binary_wire(std::span<const uint8_t> data);

}  // namespace rtls::serve
