// The compact binary ingest format (docs/formats.md §Ingest, "Binary"): little-endian, read byte by
// byte so that it is independent of the host's byte order and alignment. The decoder checks every
// length before reading, works in the caller's reused WireMessage (no allocation once its vectors have
// grown), and can skip a bad record because every record's length follows from its counts; only a
// truncated record stops the datagram, after everything before it has been delivered.
#include <fmt/format.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstring>

#include "wire_validate.hpp"

namespace rtls::serve {
namespace {

constexpr std::array<uint8_t, 4> kMagic = {'R', 'T', 'L', 'W'};
constexpr uint8_t kVersion = 1;
constexpr size_t kHeaderBytes = 8;
constexpr size_t kRecordFixedBytes = 8 + 1 + 1 + 3;  // t, tag length, flags, three counts (plus the tag)
constexpr size_t kRangeBytes = 2 + 4 + 4, kTdoaBytes = 2 + 2 + 4 + 4, kAoaBytes = 2 + 4 + 4 + 4;
constexpr uint8_t kFlagComplete = 0x01;
constexpr uint8_t kFlagDiagnostics = 0x02;       // a diagnostics block follows the AoAs
constexpr size_t kDiagnosticsHeadBytes = 2 + 2;  // per link: anchor index, mask of the registers present
constexpr uint16_t kDiagnosticsMask = (1u << kLinkDiagnosticsFields) - 1;

uint16_t get_u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
uint64_t get_u64(const uint8_t* p) { return get_u32(p) | (static_cast<uint64_t>(get_u32(p + 4)) << 32); }
double get_f32(const uint8_t* p) { return static_cast<double>(std::bit_cast<float>(get_u32(p))); }
double get_f64(const uint8_t* p) { return std::bit_cast<double>(get_u64(p)); }

void put_u16(std::vector<uint8_t>& b, uint16_t v) {
  b.push_back(static_cast<uint8_t>(v & 0xff));
  b.push_back(static_cast<uint8_t>(v >> 8));
}
void put_u32(std::vector<uint8_t>& b, uint32_t v) {
  for (int s = 0; s < 32; s += 8) b.push_back(static_cast<uint8_t>((v >> s) & 0xff));
}
void put_u64(std::vector<uint8_t>& b, uint64_t v) {
  put_u32(b, static_cast<uint32_t>(v & 0xffffffffu));
  put_u32(b, static_cast<uint32_t>(v >> 32));
}
void put_f32(std::vector<uint8_t>& b, double v) {
  put_u32(b, std::bit_cast<uint32_t>(static_cast<float>(v)));
}
void put_f64(std::vector<uint8_t>& b, double v) { put_u64(b, std::bit_cast<uint64_t>(v)); }

bool index_ok(int i) { return i >= 0 && i <= 0xffff; }

/// Decodes the record at `p` (of `size` bytes, already checked to hold it all) into `out`.
WireStatus read_record(const uint8_t* p, int n_anchors, WireMessage& out, std::string& error) {
  Epoch& e = out.epoch;
  e.clear();
  e.t = get_f64(p);
  const size_t tag_len = p[8];
  e.tag.assign(reinterpret_cast<const char*>(p + 9), tag_len);
  p += 9 + tag_len;
  const uint8_t flags = p[0];
  const size_t nr = p[1], nt = p[2], na = p[3];
  p += 4;
  if ((flags & ~(kFlagComplete | kFlagDiagnostics)) != 0) {
    error = fmt::format("field 'flags': unknown bits 0x{:02x}", flags);
    return WireStatus::kMalformed;
  }
  out.complete = (flags & kFlagComplete) != 0;
  if (nr + nt + na > static_cast<size_t>(kMaxEpochMeasurements)) {
    error = fmt::format("too many measurements: {} (at most {} per message)", nr + nt + na,
                        kMaxEpochMeasurements);
    return WireStatus::kInvalidValue;
  }
  const auto unknown = [&](const char* what, size_t i, int index) {
    error =
        fmt::format("field '{}[{}]': unknown anchor index {} (the site has {})", what, i, index, n_anchors);
    return WireStatus::kUnknownAnchor;
  };
  for (size_t i = 0; i < nr; ++i, p += kRangeBytes) {
    RangeMeas m;
    m.anchor = get_u16(p);
    if (m.anchor >= n_anchors) return unknown("ranges", i, m.anchor);
    m.range = get_f32(p + 2);
    m.sigma = get_f32(p + 6);
    e.ranges.push_back(m);
  }
  for (size_t i = 0; i < nt; ++i, p += kTdoaBytes) {
    TdoaMeas m;
    m.anchor_a = get_u16(p);
    m.anchor_b = get_u16(p + 2);
    if (m.anchor_a >= n_anchors) return unknown("tdoas.a", i, m.anchor_a);
    if (m.anchor_b >= n_anchors) return unknown("tdoas.b", i, m.anchor_b);
    m.ddiff = get_f32(p + 4);
    m.sigma = get_f32(p + 8);
    e.tdoas.push_back(m);
  }
  for (size_t i = 0; i < na; ++i, p += kAoaBytes) {
    AoaMeas m;
    m.sensor = get_u16(p);
    if (m.sensor >= n_anchors) return unknown("aoas", i, m.sensor);
    m.azimuth = get_f32(p + 2);
    m.elevation = get_f32(p + 6);
    m.sigma = get_f32(p + 10);
    e.aoas.push_back(m);
  }
  if ((flags & kFlagDiagnostics) != 0) {
    const size_t nd = *p++;
    for (size_t i = 0; i < nd; ++i) {
      LinkDiagnostics d;
      d.anchor = get_u16(p);
      const uint16_t mask = get_u16(p + 2);
      p += kDiagnosticsHeadBytes;
      if (d.anchor >= n_anchors) return unknown("diag", i, d.anchor);
      if ((mask & ~kDiagnosticsMask) != 0) {
        error = fmt::format("field 'diag[{}]': unknown register bits 0x{:04x}", i, mask);
        return WireStatus::kMalformed;
      }
      for (int f = 0; f < kLinkDiagnosticsFields; ++f) {
        if ((mask & (1u << f)) == 0) continue;
        const double v = get_f32(p);
        p += 4;
        if (std::isnan(v)) {  // present but not a number: absent registers are left out of the mask
          error = fmt::format("field 'diag[{}].{}': NaN", i, kLinkDiagnosticsFieldTable[f].name);
          return WireStatus::kInvalidValue;
        }
        d.*kLinkDiagnosticsFieldTable[f].member = v;
      }
      e.diagnostics.push_back(d);
    }
  }
  return detail::validate_epoch(e, false, error);
}

}  // namespace

void decode_binary(std::span<const uint8_t> datagram, const AnchorSet& anchors, WireSink sink, void* context,
                   DecodeCounts& counts) {
  thread_local WireMessage message;  // reused: steady state allocates nothing
  thread_local std::string error;
  const uint8_t* d = datagram.data();
  const size_t size = datagram.size();
  const auto reject = [&](WireStatus s, std::string_view where, std::string_view what) {
    detail::count_rejection(counts, s, where, what);
  };
  if (size > kMaxDatagram) {
    reject(WireStatus::kTooLarge, "datagram",
           fmt::format("{} bytes is above the limit of {}", size, kMaxDatagram));
    return;
  }
  if (size < kHeaderBytes) {
    reject(WireStatus::kMalformed, "datagram",
           fmt::format("{} bytes is shorter than the {}-byte header", size, kHeaderBytes));
    return;
  }
  if (std::memcmp(d, kMagic.data(), kMagic.size()) != 0) {
    reject(WireStatus::kMalformed, "byte 0", "bad magic (expected 'RTLW')");
    return;
  }
  if (d[4] != kVersion || d[5] != 0) {
    reject(WireStatus::kMalformed, "byte 4",
           fmt::format("unsupported version {} / reserved byte {} (expected {} / 0)", d[4], d[5], kVersion));
    return;
  }
  const size_t n_records = get_u16(d + 6);
  size_t pos = kHeaderBytes;
  for (size_t k = 0; k < n_records; ++k) {
    const auto where = [&] { return fmt::format("record {} at byte {}", k, pos); };
    // Everything up to the counts, then the measurements: two bounds checks before any read.
    if (size - pos < kRecordFixedBytes || size - pos - kRecordFixedBytes < d[pos + 8]) {
      reject(
          WireStatus::kMalformed, where(),
          fmt::format("truncated: the datagram ends at byte {} ({} of {} records read)", size, k, n_records));
      return;
    }
    const size_t counts_at = pos + 9 + d[pos + 8] + 1;
    size_t length = kRecordFixedBytes + d[pos + 8] + kRangeBytes * d[counts_at] +
                    kTdoaBytes * d[counts_at + 1] + kAoaBytes * d[counts_at + 2];
    // A diagnostics block: its count, then per link a head whose mask says how many registers follow.
    if ((d[counts_at - 1] & kFlagDiagnostics) != 0 && length < size - pos) {
      const size_t nd = d[pos + length];
      length += 1;
      for (size_t i = 0; i < nd && length <= size - pos; ++i) {
        if (size - pos - length < kDiagnosticsHeadBytes) {
          length = size - pos + 1;  // truncated inside a head
          break;
        }
        length +=
            kDiagnosticsHeadBytes +
            4 * static_cast<size_t>(std::popcount(static_cast<unsigned>(get_u16(d + pos + length + 2))));
      }
    } else if ((d[counts_at - 1] & kFlagDiagnostics) != 0) {
      length += 1;  // the count byte is missing: truncated
    }
    if (length > size - pos) {
      reject(WireStatus::kMalformed, where(),
             fmt::format("truncated: the record needs {} bytes, {} left ({} of {} records read)", length,
                         size - pos, k, n_records));
      return;
    }
    const WireStatus s = read_record(d + pos, anchors.size(), message, error);
    if (s == WireStatus::kOk) {
      ++counts.messages;
      sink(context, message);
    } else {
      reject(s, where(), error);
    }
    pos += length;
  }
  if (pos != size)
    reject(WireStatus::kMalformed, fmt::format("byte {}", pos),
           fmt::format("{} bytes after the {} records the header announces", size - pos, n_records));
}

bool is_binary_wire(std::span<const uint8_t> data) {
  return data.size() >= kMagic.size() && std::memcmp(data.data(), kMagic.data(), kMagic.size()) == 0;
}

void begin_binary(std::vector<uint8_t>& buffer) {
  buffer.assign({kMagic[0], kMagic[1], kMagic[2], kMagic[3], kVersion, 0, 0, 0});  // 0 records so far
}

bool append_binary(std::vector<uint8_t>& buffer, const Epoch& epoch, bool complete, size_t max_size) {
  if (buffer.size() < kHeaderBytes || get_u16(buffer.data() + 6) == 0xffff) return false;
  if (epoch.tag.size() > detail::kMaxTagBytes || epoch.ranges.size() > 255 || epoch.tdoas.size() > 255 ||
      epoch.aoas.size() > 255)
    return false;
  // Version 1 carries ranges, TDOAs and AoAs; an epoch with a measurement of any other kind is refused
  // whole rather than sent without it (JSON carries every kind).
  if (epoch.count() != static_cast<int>(epoch.ranges.size() + epoch.tdoas.size() + epoch.aoas.size()))
    return false;
  for (const auto& m : epoch.ranges)
    if (!index_ok(m.anchor)) return false;
  for (const auto& m : epoch.tdoas)
    if (!index_ok(m.anchor_a) || !index_ok(m.anchor_b)) return false;
  for (const auto& m : epoch.aoas)
    if (!index_ok(m.sensor)) return false;
  const size_t length = kRecordFixedBytes + epoch.tag.size() + kRangeBytes * epoch.ranges.size() +
                        kTdoaBytes * epoch.tdoas.size() + kAoaBytes * epoch.aoas.size();
  size_t diag_bytes = 0;
  if (!epoch.diagnostics.empty()) {
    if (epoch.diagnostics.size() > 255) return false;
    diag_bytes = 1;
    for (const LinkDiagnostics& d : epoch.diagnostics) {
      if (!index_ok(d.anchor)) return false;
      diag_bytes += kDiagnosticsHeadBytes;
      for (const LinkDiagnosticsField& f : kLinkDiagnosticsFieldTable)
        if (!std::isnan(d.*f.member)) diag_bytes += 4;
    }
  }
  if (buffer.size() + length + diag_bytes > max_size) return false;
  put_f64(buffer, epoch.t);
  buffer.push_back(static_cast<uint8_t>(epoch.tag.size()));
  buffer.insert(buffer.end(), epoch.tag.begin(), epoch.tag.end());
  buffer.push_back(static_cast<uint8_t>((complete ? kFlagComplete : 0) |
                                        (epoch.diagnostics.empty() ? 0 : kFlagDiagnostics)));
  buffer.push_back(static_cast<uint8_t>(epoch.ranges.size()));
  buffer.push_back(static_cast<uint8_t>(epoch.tdoas.size()));
  buffer.push_back(static_cast<uint8_t>(epoch.aoas.size()));
  for (const auto& m : epoch.ranges) {
    put_u16(buffer, static_cast<uint16_t>(m.anchor));
    put_f32(buffer, m.range);
    put_f32(buffer, m.sigma);
  }
  for (const auto& m : epoch.tdoas) {
    put_u16(buffer, static_cast<uint16_t>(m.anchor_a));
    put_u16(buffer, static_cast<uint16_t>(m.anchor_b));
    put_f32(buffer, m.ddiff);
    put_f32(buffer, m.sigma);
  }
  for (const auto& m : epoch.aoas) {
    put_u16(buffer, static_cast<uint16_t>(m.sensor));
    put_f32(buffer, m.azimuth);
    put_f32(buffer, m.elevation);
    put_f32(buffer, m.sigma);
  }
  if (!epoch.diagnostics.empty()) {
    buffer.push_back(static_cast<uint8_t>(epoch.diagnostics.size()));
    for (const LinkDiagnostics& d : epoch.diagnostics) {
      uint16_t mask = 0;
      for (int f = 0; f < kLinkDiagnosticsFields; ++f)
        if (!std::isnan(d.*kLinkDiagnosticsFieldTable[f].member))
          mask = static_cast<uint16_t>(mask | (1u << f));
      put_u16(buffer, static_cast<uint16_t>(d.anchor));
      put_u16(buffer, mask);
      for (int f = 0; f < kLinkDiagnosticsFields; ++f)
        if ((mask & (1u << f)) != 0) put_f32(buffer, d.*kLinkDiagnosticsFieldTable[f].member);
    }
  }
  const uint16_t n = static_cast<uint16_t>(get_u16(buffer.data() + 6) + 1);
  buffer[6] = static_cast<uint8_t>(n & 0xff);
  buffer[7] = static_cast<uint8_t>(n >> 8);
  return true;
}

void end_binary(std::vector<uint8_t>& buffer) {
  // append_binary keeps the header's record count current, so a datagram is valid after every append;
  // this only repairs a buffer that was never begun.
  if (buffer.size() < kHeaderBytes) begin_binary(buffer);
}

}  // namespace rtls::serve
