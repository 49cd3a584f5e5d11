// JSON-lines ingest (docs/formats.md §Ingest, "JSON lines"): one message per line, either one
// measurement ("type": the kind's name, "range" | "tdoa" | "aoa" | …) or a whole epoch (an array per
// kind, "ranges", "tdoas", "aoas", …). The fields of each kind come from core/measurement_fields.hpp.
// Parsed with nlohmann-json into a DOM; a syntax error is caught and reported by byte offset, every
// other problem by field name. Integer ids are taken as their decimal text ("7" and 7 are one anchor).
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "rtls/core/measurement_fields.hpp"
#include "wire_validate.hpp"

namespace rtls::serve {
namespace {

using nlohmann::json;

/// Reads fields of one JSON object; the first problem is kept in `status` / `error` and later reads
/// are no-ops, so a message is parsed straight through and checked once at the end.
class Fields {
 public:
  Fields(const json& object, std::string prefix, WireStatus& status, std::string& error)
      : o_(object), prefix_(std::move(prefix)), status_(status), error_(error) {}

  bool ok() const { return status_ == WireStatus::kOk; }

  double number(const char* key, std::optional<double> fallback = std::nullopt) {
    if (!ok()) return 0.0;
    const auto it = o_.find(key);
    if (it == o_.end()) {
      if (fallback) return *fallback;
      fail(WireStatus::kMalformed, key, "missing");
      return 0.0;
    }
    if (!it->is_number()) {
      fail(WireStatus::kMalformed, key, fmt::format("expected a number, got {}", it->type_name()));
      return 0.0;
    }
    return it->get<double>();
  }

  /// A string, or an integer taken as its decimal text.
  bool id(const char* key, std::string& out) {
    if (!ok()) return false;
    const auto it = o_.find(key);
    if (it == o_.end()) return fail(WireStatus::kMalformed, key, "missing");
    if (it->is_string()) {
      out = it->get_ref<const std::string&>();
    } else if (it->is_number_integer()) {
      out =
          it->is_number_unsigned() ? std::to_string(it->get<uint64_t>()) : std::to_string(it->get<int64_t>());
    } else {
      return fail(WireStatus::kMalformed, key, fmt::format("expected a string, got {}", it->type_name()));
    }
    return true;
  }

  int anchor(const char* key, const AnchorSet& anchors) {
    if (!id(key, scratch_)) return -1;
    const auto index = anchors.find(scratch_);
    if (!index) {
      fail(WireStatus::kUnknownAnchor, key, fmt::format("unknown anchor '{}'", scratch_));
      return -1;
    }
    return *index;
  }

  bool fail(WireStatus s, const char* key, std::string_view what) {
    if (ok()) {
      status_ = s;
      error_ = fmt::format("field '{}{}': {}", prefix_, key, what);
    }
    return false;
  }

 private:
  const json& o_;
  std::string prefix_;
  WireStatus& status_;
  std::string& error_;
  std::string scratch_;
};

template <class M>
void read_common(Fields& f, M& m) {
  m.sigma = f.number("sigma", 0.0);
  m.weight = f.number("weight", 1.0);
  m.quality = f.number("quality", kNaN);
}

/// One measurement of kind K from the fields of its object: its anchors, its values, the common fields.
template <class K>
K read_kind(Fields& f, const AnchorSet& anchors) {
  K m;
  for (const auto& a : MeasurementFields<K>::kAnchors) m.*a.member = f.anchor(a.name.data(), anchors);
  for (const auto& v : MeasurementFields<K>::kValues) m.*v.member = f.number(v.name.data());
  read_common(f, m);
  return m;
}

/// "range, tdoa or aoa" (the kName of every kind), or with `lists` the quoted array names.
std::string kind_names(bool lists) {
  std::string out;
  const int n = std::tuple_size_v<MeasurementKinds>;
  int i = 0;
  Epoch e;
  for_each_kind(e, [&](const auto& list) {
    using K = KindOf<decltype(list)>;
    if (i > 0) out += i == n - 1 ? " or " : ", ";
    out += lists ? fmt::format("\"{}\"", MeasurementFields<K>::kList) : std::string(K::kName);
    ++i;
  });
  return out;
}

/// The array `key` of an epoch message into `out` (absent = empty).
template <class K>
void read_array(const json& j, const AnchorSet& anchors, std::vector<K>& out, WireStatus& status,
                std::string& error) {
  const char* key = MeasurementFields<K>::kList.data();
  const auto it = j.find(key);
  if (it == j.end() || status != WireStatus::kOk) return;
  for (size_t i = 0; i < it->size() && status == WireStatus::kOk; ++i) {
    const json& item = (*it)[i];
    Fields f(item, fmt::format("{}[{}].", key, i), status, error);
    if (!item.is_object()) {
      status = WireStatus::kMalformed;
      error = fmt::format("field '{}[{}]': expected an object, got {}", key, i, item.type_name());
      return;
    }
    out.push_back(read_kind<K>(f, anchors));
  }
}

// "diag": [{"anchor": id, "fp_ampl1": …}, …]: receive registers per anchor link, in either form of
// message. A register that is absent or null is not reported.
void read_diagnostics(const json& j, const AnchorSet& anchors, Epoch& e, WireStatus& status,
                      std::string& error) {
  const auto it = j.find("diag");
  if (it == j.end() || status != WireStatus::kOk) return;
  if (!it->is_array()) {
    status = WireStatus::kMalformed;
    error = fmt::format("field 'diag': expected an array, got {}", it->type_name());
    return;
  }
  if (it->size() > static_cast<size_t>(kMaxEpochMeasurements)) {
    status = WireStatus::kInvalidValue;
    error =
        fmt::format("too many diagnostics: {} (at most {} per message)", it->size(), kMaxEpochMeasurements);
    return;
  }
  for (size_t i = 0; i < it->size() && status == WireStatus::kOk; ++i) {
    const json& item = (*it)[i];
    if (!item.is_object()) {
      status = WireStatus::kMalformed;
      error = fmt::format("field 'diag[{}]': expected an object, got {}", i, item.type_name());
      return;
    }
    Fields f(item, fmt::format("diag[{}].", i), status, error);
    LinkDiagnostics d;
    d.anchor = f.anchor("anchor", anchors);
    for (const LinkDiagnosticsField& field : kLinkDiagnosticsFieldTable) {
      const auto v = item.find(field.name);
      if (v != item.end() && !v->is_null()) d.*field.member = f.number(field.name);
    }
    e.diagnostics.push_back(d);
  }
}

json common_fields(double sigma, double weight, double quality) {
  json j = json::object();
  if (sigma != 0.0) j["sigma"] = sigma;
  if (weight != 1.0) j["weight"] = weight;
  if (!std::isnan(quality)) j["quality"] = quality;
  return j;
}

const std::string& id_of(const AnchorSet& anchors, int index) {
  static const std::string unknown = "?";
  return index >= 0 && index < anchors.size() ? anchors[index].id : unknown;
}

json diagnostics_json(const LinkDiagnostics& d, const AnchorSet& anchors) {
  json j = json::object();
  j["anchor"] = id_of(anchors, d.anchor);
  for (const LinkDiagnosticsField& f : kLinkDiagnosticsFieldTable)
    if (!std::isnan(d.*f.member)) j[f.name] = d.*f.member;
  return j;
}

template <class K>
json kind_json(const K& m, const AnchorSet& anchors) {
  json j = common_fields(m.sigma, m.weight, m.quality);
  for (const auto& a : MeasurementFields<K>::kAnchors) j[std::string(a.name)] = id_of(anchors, m.*a.member);
  for (const auto& v : MeasurementFields<K>::kValues) j[std::string(v.name)] = m.*v.member;
  return j;
}

void write_diagnostics(json& j, const Epoch& e, const AnchorSet& anchors) {
  if (e.diagnostics.empty()) return;
  auto& a = j["diag"] = json::array();
  for (const LinkDiagnostics& d : e.diagnostics) a.push_back(diagnostics_json(d, anchors));
}

// The line as a JSON object, or the status and error of why it is not one.
WireStatus parse_object(std::string_view line, json& j, std::string& error) {
  if (line.size() > kMaxJsonLine) {
    error = fmt::format("{} bytes is above the line limit of {}", line.size(), kMaxJsonLine);
    return WireStatus::kTooLarge;
  }
  try {
    j = json::parse(line.begin(), line.end());
  } catch (const json::parse_error& e) {
    error = fmt::format("invalid JSON at byte {}", e.byte);
    return WireStatus::kMalformed;
  } catch (const json::out_of_range& e) {  // a number beyond double, e.g. 1e999
    error = e.what();
    if (const size_t at = error.find("number overflow"); at != std::string::npos) error.erase(0, at);
    return WireStatus::kInvalidValue;
  } catch (const json::exception& e) {
    error = e.what();
    return WireStatus::kMalformed;
  }
  if (!j.is_object()) {
    error = fmt::format("expected a JSON object, got {}", j.type_name());
    return WireStatus::kMalformed;
  }
  return WireStatus::kOk;
}

// {"t", "tag", "ranges": [...], "tdoas": [...], ..., "complete"}: a whole epoch in one message.
WireStatus read_epoch_form(const json& j, const AnchorSet& anchors, Fields& top, WireStatus& status,
                           WireMessage& out, std::string& error) {
  Epoch& e = out.epoch;
  size_t total = 0;
  bool arrays = true;
  for_each_kind(e, [&](const auto& list) {
    const char* key = MeasurementFields<KindOf<decltype(list)>>::kList.data();
    const auto it = j.find(key);
    if (it == j.end() || !arrays) return;
    if (!it->is_array()) {
      top.fail(WireStatus::kMalformed, key, fmt::format("expected an array, got {}", it->type_name()));
      arrays = false;
      return;
    }
    total += it->size();
  });
  if (!arrays) return status;
  if (total > static_cast<size_t>(kMaxEpochMeasurements)) {
    error = fmt::format("too many measurements: {} (at most {} per message)", total, kMaxEpochMeasurements);
    return WireStatus::kInvalidValue;
  }
  out.complete = true;
  if (const auto it = j.find("complete"); it != j.end()) {
    if (!it->is_boolean()) {
      top.fail(WireStatus::kMalformed, "complete", "expected true or false");
      return status;
    }
    out.complete = it->get<bool>();
  }
  for_each_kind(e, [&](auto& list) { read_array(j, anchors, list, status, error); });
  read_diagnostics(j, anchors, e, status, error);
  if (status != WireStatus::kOk) return status;
  return detail::validate_epoch(e, false, error);
}

// {"t", "tag", "type": "<kind>", <the kind's fields>}: one measurement, part of an epoch still open.
WireStatus read_single_form(const json& j, const AnchorSet& anchors, Fields& top, WireStatus& status,
                            WireMessage& out, std::string& error) {
  Epoch& e = out.epoch;
  out.complete = false;
  const auto type = j.find("type");
  if (type == j.end() || !type->is_string()) {
    top.fail(
        WireStatus::kMalformed, "type",
        type == j.end() ? fmt::format("missing (and no {} array)", kind_names(true)) : "expected a string");
    return status;
  }
  const auto& name = type->get_ref<const std::string&>();
  bool known = false;
  for_each_kind(e, [&](auto& list) {
    using K = KindOf<decltype(list)>;
    if (name != K::kName) return;
    list.push_back(read_kind<K>(top, anchors));
    known = true;
  });
  if (!known)
    top.fail(WireStatus::kMalformed, "type", fmt::format("'{}' is not {}", name, kind_names(false)));
  read_diagnostics(j, anchors, e, status, error);
  if (status != WireStatus::kOk) return status;
  return detail::validate_epoch(e, true, error);
}

}  // namespace

WireStatus decode_json_message(std::string_view line, const AnchorSet& anchors, WireMessage& out,
                               std::string& error) {
  json j;
  if (const WireStatus parsed = parse_object(line, j, error); parsed != WireStatus::kOk) return parsed;
  WireStatus status = WireStatus::kOk;
  Epoch& e = out.epoch;
  e.clear();
  Fields top(j, "", status, error);
  e.t = top.number("t");
  top.id("tag", e.tag);
  if (!top.ok()) return status;
  bool epoch_form = false;
  for_each_kind(e, [&](const auto& list) {
    epoch_form = epoch_form || j.contains(MeasurementFields<KindOf<decltype(list)>>::kList.data());
  });
  return epoch_form ? read_epoch_form(j, anchors, top, status, out, error)
                    : read_single_form(j, anchors, top, status, out, error);
}

void decode_json_lines(std::string_view text, const AnchorSet& anchors, WireSink sink, void* context,
                       DecodeCounts& counts) {
  thread_local WireMessage message;
  thread_local std::string error;
  size_t line_no = 0;
  while (!text.empty()) {
    ++line_no;
    const size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    const WireStatus s = decode_json_message(line, anchors, message, error);
    if (s == WireStatus::kOk) {
      ++counts.messages;
      sink(context, message);
    } else {
      detail::count_rejection(counts, s, fmt::format("line {}", line_no), error);
    }
  }
}

std::string encode_json(const Epoch& epoch, bool complete, const AnchorSet& anchors) {
  json j;
  j["t"] = epoch.t;
  j["tag"] = epoch.tag;
  if (!complete && epoch.count() == 1) {
    for_each_kind(epoch, [&](const auto& list) {
      if (list.empty()) return;
      j.update(kind_json(list[0], anchors));
      j["type"] = KindOf<decltype(list)>::kName;
    });
    write_diagnostics(j, epoch, anchors);
    return j.dump();
  }
  bool first = true;  // an empty epoch is written as an empty first list
  for_each_kind(epoch, [&](const auto& list) {
    if (!list.empty() || (first && epoch.count() == 0)) {
      auto& a = j[std::string(MeasurementFields<KindOf<decltype(list)>>::kList)] = json::array();
      for (const auto& m : list) a.push_back(kind_json(m, anchors));
    }
    first = false;
  });
  if (!complete) j["complete"] = false;
  write_diagnostics(j, epoch, anchors);
  return j.dump();
}

}  // namespace rtls::serve
