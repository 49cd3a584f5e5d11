#include "rtls/core/fix.hpp"

#include <array>
#include <charconv>
#include <utility>

#include "rtls/core/method_names.hpp"

namespace rtls {
namespace {

constexpr std::array<std::pair<Method, std::string_view>, 16> kMethodNames{{
    {Method::kTrilateration, "trilateration"},
    {Method::kLs, "ls"},
    {Method::kLsCentred, "ls-centred"},
    {Method::kWls, "wls"},
    {Method::kGn, "gn"},
    {Method::kLm, "lm"},
    {Method::kRobust, "robust"},
    {Method::kChan, "chan"},
    {Method::kTdoaClosed, "tdoa-closed"},
    {Method::kAoaMidpoint, "aoa-midpoint"},
    {Method::kAoaLs, "aoa-ls"},
    {Method::kHybrid, "hybrid"},
    {Method::kKf, "kf"},
    {Method::kEkf, "ekf"},
    {Method::kUkf, "ukf"},
    {Method::kConsensus, "consensus"},
}};

constexpr std::array<std::pair<uint32_t, std::string_view>, 18> kFlagNames{{
    {fix_flag::kAmbiguous, "ambiguous"},
    {fix_flag::kFixedHeight, "fixed_height"},
    {fix_flag::kNotConverged, "not_converged"},
    {fix_flag::kWeakGeometry, "weak_geometry"},
    {fix_flag::kOutliers, "outliers"},
    {fix_flag::kClamped, "clamped"},
    {fix_flag::kFallback, "fallback"},
    {fix_flag::kHighResidual, "high_residual"},
    {fix_flag::kOutsideHull, "outside_hull"},
    {fix_flag::kGated, "gated"},
    {fix_flag::kCoasted, "coasted"},
    {fix_flag::kReinitialised, "reinitialised"},
    {fix_flag::kGateOpen, "gate_open"},
    {fix_flag::kDiverged, "diverged"},
    {fix_flag::kDuplicate, "duplicate"},
    {fix_flag::kSmoothed, "smoothed"},
    {fix_flag::kNlos, "nlos"},
    {fix_flag::kUnconfirmed, "unconfirmed"},
}};

}  // namespace

std::string_view method_name(Method m) {
  for (const auto& [method, name] : kMethodNames)
    if (method == m) return name;
  return "unknown";
}

std::optional<Method> method_from_name(std::string_view name) {
  // ASCII case does not matter: "GN" is the dissertation's name for gn.
  const auto same = [](std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i) {
      const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; };
      if (lower(a[i]) != lower(b[i])) return false;
    }
    return true;
  };
  for (const auto& [method, n] : kMethodNames)
    if (same(n, name)) return method;
  return std::nullopt;
}

std::string method_list(bool one_shot) {
  std::string out;
  for (const auto& [method, name] : kMethodNames) {
    if (one_shot && (method == Method::kKf || method == Method::kEkf || method == Method::kUkf)) continue;
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

std::vector<std::string_view> method_names() {
  std::vector<std::string_view> out;
  for (const auto& [method, name] : kMethodNames) out.push_back(name);
  return out;
}

std::string flags_to_string(uint32_t flags) {
  std::string out;
  for (const auto& [bit, name] : kFlagNames) {
    if ((flags & bit) == 0) continue;
    if (!out.empty()) out += '|';
    out += name;
  }
  return out;
}

std::optional<uint32_t> flags_from_string(std::string_view text) {
  if (text.empty()) return 0u;
  uint32_t value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc() && ptr == text.data() + text.size()) {
    // Only bits that have a name: the writer prints names, so others would not survive a round trip.
    uint32_t known = 0;
    for (const auto& [bit, name] : kFlagNames) known |= bit;
    if ((value & ~known) != 0) return std::nullopt;
    return value;
  }
  uint32_t flags = 0;
  while (!text.empty()) {
    const auto bar = text.find('|');
    const std::string_view token = text.substr(0, bar);
    bool known = false;
    for (const auto& [bit, name] : kFlagNames) {
      if (name == token) {
        flags |= bit;
        known = true;
      }
    }
    if (!known) return std::nullopt;
    if (bar == std::string_view::npos) break;
    text.remove_prefix(bar + 1);
  }
  return flags;
}

std::string_view link_channel_name(uint8_t channel) {
  switch (channel) {
    case 0:
      return "los";
    case 1:
      return "nlos";
    case 2:
      return "mp";
    default:
      return "?";
  }
}

}  // namespace rtls
