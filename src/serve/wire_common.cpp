// What the two wire decoders share: status names, counters and the value rules of a decoded epoch.
#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <numbers>

#include "rtls/core/measurement_fields.hpp"
#include "rtls/models/kinds.hpp"
#include "rtls/serve/text.hpp"
#include "wire_validate.hpp"

namespace rtls::serve {

const char* wire_status_name(WireStatus s) {
  switch (s) {
    case WireStatus::kOk:
      return "ok";
    case WireStatus::kMalformed:
      return "malformed";
    case WireStatus::kUnknownAnchor:
      return "unknown anchor";
    case WireStatus::kInvalidValue:
      return "invalid value";
    case WireStatus::kTooLarge:
      return "too large";
  }
  return "unknown status";
}

void DecodeCounts::add(const DecodeCounts& o) {
  messages += o.messages;
  malformed += o.malformed;
  unknown_anchor += o.unknown_anchor;
  invalid += o.invalid;
  too_large += o.too_large;
  if (first_error.empty()) first_error = o.first_error;
  if (!o.last_error.empty()) last_error = o.last_error;
}

namespace detail {
namespace {

std::string field(bool single, const char* array, size_t i, const char* name) {
  return single ? fmt::format("field '{}'", name) : fmt::format("field '{}[{}].{}'", array, i, name);
}

/// Checks sigma, weight and quality of one measurement; false with `error` set on the first bad one.
template <class M>
bool check_common(const M& m, bool single, const char* array, size_t i, std::string& error) {
  if (!std::isfinite(m.sigma) || m.sigma < 0.0) {
    error =
        fmt::format("{}: sigma must be finite and >= 0, got {}", field(single, array, i, "sigma"), m.sigma);
    return false;
  }
  if (!std::isfinite(m.weight) || m.weight <= 0.0) {
    error =
        fmt::format("{}: weight must be finite and > 0, got {}", field(single, array, i, "weight"), m.weight);
    return false;
  }
  if (std::isinf(m.quality)) {
    error = fmt::format("{}: quality must be finite", field(single, array, i, "quality"));
    return false;
  }
  return true;
}

bool check_finite(double v, bool single, const char* array, size_t i, const char* name, std::string& error) {
  if (std::isfinite(v)) return true;
  error = fmt::format("{}: expected a finite number, got {}", field(single, array, i, name), v);
  return false;
}

// The value rules beyond finiteness, with the field they concern. A kind without rules of its own here
// gets its model's check (models/kinds.hpp).
template <class K>
bool check_domain(const K& m, bool single, const char* array, size_t i, std::string& error) {
  if (const char* bad = models::Model<K>::check(m)) {
    error = fmt::format("{}: {}", field(single, array, i, MeasurementFields<K>::kValues[0].name.data()), bad);
    return false;
  }
  return true;
}
// A range is a distance. A little below 0 is a short range with a biased antenna delay (a few
// centimetres too long): it is solved, and the fix is flagged. Below kMinRange no delay error
// explains it, and the measurement would pull the fix away: refused, as any impossible value.
constexpr double kMinRange = -1.0;  // m
bool check_domain(const RangeMeas& m, bool single, const char* array, size_t i, std::string& error) {
  if (m.range >= kMinRange) return true;
  error = fmt::format("{}: {} m is not a distance (down to {} m is taken as a biased short range)",
                      field(single, array, i, "range"), m.range, kMinRange);
  return false;
}
bool check_domain(const TdoaMeas& m, bool single, const char* array, size_t i, std::string& error) {
  if (m.anchor_a != m.anchor_b) return true;
  error = fmt::format("{}: the pair needs two different anchors", field(single, array, i, "b"));
  return false;
}
bool check_domain(const AoaMeas& m, bool single, const char* array, size_t i, std::string& error) {
  if (std::abs(m.azimuth) > 2.0 * std::numbers::pi) {
    error = fmt::format("{}: {} rad is outside [-2pi, 2pi]", field(single, array, i, "azimuth"), m.azimuth);
    return false;
  }
  if (m.elevation < 0.0 || m.elevation > std::numbers::pi) {
    error = fmt::format("{}: {} rad is outside [0, pi] (a polar angle from +Z)",
                        field(single, array, i, "elevation"), m.elevation);
    return false;
  }
  return true;
}

}  // namespace

WireStatus validate_epoch(const Epoch& e, bool single, std::string& error) {
  constexpr auto bad = WireStatus::kInvalidValue;
  if (!std::isfinite(e.t)) {
    error = fmt::format("field 't': expected a finite number, got {}", e.t);
    return bad;
  }
  if (e.tag.empty() || e.tag.size() > kMaxTagBytes) {
    error = fmt::format("field 'tag': must have 1 to {} bytes, got {}", kMaxTagBytes, e.tag.size());
    return bad;
  }
  for (const char c : e.tag) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      error = fmt::format("field 'tag': control character 0x{:02x}", u);
      return bad;
    }
  }
  // Ids travel on into JSON, MQTT topics and the history: only text that every one of them takes.
  if (!valid_utf8(e.tag)) {
    error = fmt::format("field 'tag': not valid UTF-8 ('{}')", printable(e.tag, 32));
    return bad;
  }
  if (e.count() > kMaxEpochMeasurements) {
    error =
        fmt::format("too many measurements: {} (at most {} per message)", e.count(), kMaxEpochMeasurements);
    return bad;
  }
  bool ok = true;
  for_each_kind(e, [&](const auto& list) {
    using K = KindOf<decltype(list)>;
    const char* array = MeasurementFields<K>::kList.data();
    for (size_t i = 0; i < list.size() && ok; ++i) {
      for (const auto& v : MeasurementFields<K>::kValues)
        ok = ok && check_finite(list[i].*v.member, single, array, i, v.name.data(), error);
      ok = ok && check_common(list[i], single, array, i, error) &&
           check_domain(list[i], single, array, i, error);
    }
  });
  if (!ok) return bad;
  if (e.diagnostics.size() > static_cast<size_t>(kMaxEpochMeasurements)) {
    error = fmt::format("too many diagnostics: {} (at most {} per message)", e.diagnostics.size(),
                        kMaxEpochMeasurements);
    return bad;
  }
  for (size_t i = 0; i < e.diagnostics.size(); ++i) {
    const LinkDiagnostics& d = e.diagnostics[i];
    for (size_t j = 0; j < i; ++j)
      if (e.diagnostics[j].anchor == d.anchor) {
        error = fmt::format("field 'diag[{}].anchor': a second record for the anchor of diag[{}]", i, j);
        return bad;
      }
    for (const LinkDiagnosticsField& f : kLinkDiagnosticsFieldTable) {
      const double v = d.*f.member;
      if (std::isnan(v)) continue;  // not reported
      if (!std::isfinite(v) || v < f.min || (f.strict && v == f.min)) {
        error =
            fmt::format("field 'diag[{}].{}': {} is out of range (must be finite{})", i, f.name, v,
                        std::isfinite(f.min) ? fmt::format(" and {} {}", f.strict ? ">" : ">=", f.min) : "");
        return bad;
      }
    }
  }
  return WireStatus::kOk;
}

void count_rejection(DecodeCounts& counts, WireStatus status, std::string_view where,
                     std::string_view error) {
  switch (status) {
    case WireStatus::kOk:
      return;
    case WireStatus::kMalformed:
      ++counts.malformed;
      break;
    case WireStatus::kUnknownAnchor:
      ++counts.unknown_anchor;
      break;
    case WireStatus::kInvalidValue:
      ++counts.invalid;
      break;
    case WireStatus::kTooLarge:
      ++counts.too_large;
      break;
  }
  counts.last_error.clear();
  fmt::format_to(std::back_inserter(counts.last_error), "{}: {}", where, error);
  if (counts.first_error.empty()) counts.first_error = counts.last_error;
}

}  // namespace detail
}  // namespace rtls::serve
