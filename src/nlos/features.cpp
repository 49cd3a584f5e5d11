#include "rtls/nlos/features.hpp"

#include <cmath>
#include <stdexcept>

#include "rtls/nlos/link_diagnostics.hpp"

namespace rtls::nlos {
namespace {

struct Names {
  Feature feature;
  std::string_view column, ours;
};
constexpr std::array<Names, kFeatureCount> kNames{{
    {Feature::kDist, "Dist", "dist"},
    {Feature::kFpIndex, "FP", "fp_index"},
    {Feature::kFpAmpl1, "FPAmp1", "fp_ampl1"},
    {Feature::kFpAmpl2, "FPAmp2", "fp_ampl2"},
    {Feature::kFpAmpl3, "FPAmp3", "fp_ampl3"},
    {Feature::kCirPower, "CIR", "cir_power"},
    {Feature::kStdNoise, "stdN", "std_noise"},
    {Feature::kMaxNoise, "maxN", "max_noise"},
    {Feature::kRxpacc, "preamCnt", "rxpacc"},
    {Feature::kFpLevel, "RSS_CIR", "fp_level"},
    {Feature::kRxLevel, "RSS_FP", "rx_level"},
    {Feature::kPowerDiff, "powerDiff", "power_diff"},
    {Feature::kSnr, "snr", "snr"},
    {Feature::kPowerDif, "power_dif", "power_dif"},
}};

const Names& names(Feature f) { return kNames[static_cast<size_t>(f)]; }

// Raw value of a register feature (NaN for a derived level).
double raw(const ChannelReading& r, Feature f) {
  const double* v = register_field(r, f);
  return v != nullptr ? *v : kNaN;
}

bool derived(Feature f) {
  return f == Feature::kFpLevel || f == Feature::kRxLevel || f == Feature::kPowerDiff;
}

// The register a derived level cannot do without that is missing or out of range, if any.
std::optional<FeatureProblem> level_inputs(const ChannelReading& r, Feature f) {
  static constexpr Feature kFp[] = {Feature::kFpAmpl1, Feature::kFpAmpl2, Feature::kFpAmpl3,
                                    Feature::kRxpacc};
  static constexpr Feature kRx[] = {Feature::kCirPower, Feature::kRxpacc};
  auto check = [&](std::span<const Feature> inputs) -> std::optional<FeatureProblem> {
    for (Feature in : inputs) {
      const double v = raw(r, in);
      if (std::isnan(v)) return FeatureProblem{in, "is missing"};
      if (!std::isfinite(v)) return FeatureProblem{in, "is not finite"};
      if (v < 0.0 || (in == Feature::kRxpacc && v == 0.0)) return FeatureProblem{in, "is out of range"};
    }
    return std::nullopt;
  };
  if (f != Feature::kRxLevel)
    if (auto bad = check(kFp)) return bad;
  if (f != Feature::kFpLevel) return check(kRx);
  return std::nullopt;
}

}  // namespace

double* register_field(ChannelReading& r, Feature f) {
  switch (f) {
    case Feature::kDist:
      return &r.dist;
    case Feature::kFpIndex:
      return &r.fp_index;
    case Feature::kFpAmpl1:
      return &r.fp_ampl1;
    case Feature::kFpAmpl2:
      return &r.fp_ampl2;
    case Feature::kFpAmpl3:
      return &r.fp_ampl3;
    case Feature::kCirPower:
      return &r.cir_power;
    case Feature::kStdNoise:
      return &r.std_noise;
    case Feature::kMaxNoise:
      return &r.max_noise;
    case Feature::kRxpacc:
      return &r.rxpacc;
    case Feature::kSnr:
      return &r.snr;
    case Feature::kPowerDif:
      return &r.power_dif;
    default:
      return nullptr;
  }
}

LinkDiagnostics link_diagnostics(const RxDiagnostics& d, int anchor) {
  LinkDiagnostics l;
  l.anchor = anchor;
  l.fp_ampl1 = d.fp_ampl1;
  l.fp_ampl2 = d.fp_ampl2;
  l.fp_ampl3 = d.fp_ampl3;
  l.cir_power = d.cir_power;
  l.std_noise = d.std_noise;
  l.rxpacc = d.rxpacc;
  return l;
}

ChannelReading reading_of(const RxDiagnostics& d, double dist) {
  return reading_of(link_diagnostics(d, -1), dist);
}

ChannelReading reading_of(const LinkDiagnostics& d, double dist) {
  ChannelReading r;
  r.dist = dist;
  r.fp_index = d.fp_index;
  r.fp_ampl1 = d.fp_ampl1;
  r.fp_ampl2 = d.fp_ampl2;
  r.fp_ampl3 = d.fp_ampl3;
  r.cir_power = d.cir_power;
  r.std_noise = d.std_noise;
  r.max_noise = d.max_noise;
  r.rxpacc = d.rxpacc;
  r.snr = d.snr;
  r.power_dif = d.power_dif;
  return r;
}

std::optional<double> power_constant(int prf_mhz) {
  if (prf_mhz == 16) return 113.77;
  if (prf_mhz == 64) return 121.74;
  return std::nullopt;
}

PowerLevels power_levels(const ChannelReading& r, double a) {
  PowerLevels out;
  const double n2 = r.rxpacc * r.rxpacc;
  if (!(r.rxpacc > 0.0) || !std::isfinite(n2)) return out;
  const double fp = r.fp_ampl1 * r.fp_ampl1 + r.fp_ampl2 * r.fp_ampl2 + r.fp_ampl3 * r.fp_ampl3;
  if (fp > 0.0 && std::isfinite(fp)) out.fp = 10.0 * std::log10(fp / n2) - a;
  const double rx = r.cir_power * 131072.0;  // 2¹⁷
  if (rx > 0.0 && std::isfinite(rx)) out.rx = 10.0 * std::log10(rx / n2) - a;
  return out;
}

std::string_view column_name(Feature f) { return names(f).column; }
std::string_view feature_name(Feature f) { return names(f).ours; }

std::optional<Feature> feature_by_name(std::string_view name) {
  for (const auto& n : kNames)
    if (name == n.column || name == n.ours) return n.feature;
  return std::nullopt;
}

FeatureList all_features() {
  FeatureList out;
  for (int i = 0; i < kTableFeatureCount; ++i) out.push_back(kNames[static_cast<size_t>(i)].feature);
  return out;
}

FeatureList util_features() { return {Feature::kSnr, Feature::kPowerDif}; }

FeatureList script_features() { return {Feature::kDist, Feature::kFpAmpl1, Feature::kCirPower}; }

FeatureList parse_feature_list(std::string_view text) {
  if (text == "all") return all_features();
  if (text == "script") return script_features();
  if (text == "util") return util_features();
  FeatureList out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(',', start), text.size());
    const std::string_view item = text.substr(start, end - start);
    const auto f = feature_by_name(item);
    if (!f)
      throw std::invalid_argument("unknown feature '" + std::string(item) +
                                  "' (known: " + format_feature_list(all_features()) + "," +
                                  format_feature_list(util_features()) + ", or all, script, util)");
    for (Feature g : out)
      if (g == *f) throw std::invalid_argument("feature '" + std::string(item) + "' is listed twice");
    out.push_back(*f);
    start = end + 1;
  }
  return out;
}

std::string format_feature_list(const FeatureList& list) {
  std::string out;
  for (Feature f : list) {
    if (!out.empty()) out += ',';
    out += feature_name(f);
  }
  return out;
}

double feature_value(const ChannelReading& r, Feature f, double a) {
  if (!derived(f)) return raw(r, f);
  const PowerLevels l = power_levels(r, a);
  if (f == Feature::kFpLevel) return l.fp;
  if (f == Feature::kRxLevel) return l.rx;
  return l.diff();
}

std::string describe(const FeatureProblem& p) {
  return "feature " + std::string(feature_name(p.feature)) + " " + p.what;
}

std::optional<FeatureProblem> extract_features(const ChannelReading& r, const FeatureList& list,
                                               std::span<double> out, double a) {
  for (size_t i = 0; i < list.size(); ++i) {
    const Feature f = list[i];
    if (derived(f)) {
      if (auto bad = level_inputs(r, f)) return bad;
    }
    const double v = feature_value(r, f, a);
    if (std::isnan(v)) return FeatureProblem{f, derived(f) ? "is out of range" : "is missing"};
    if (!std::isfinite(v)) return FeatureProblem{f, "is not finite"};
    const bool positive = f == Feature::kDist || f == Feature::kSnr;
    const bool non_negative = !derived(f) && !positive && f != Feature::kPowerDif;
    if ((positive && v <= 0.0) || (non_negative && v < 0.0) || (f == Feature::kRxpacc && v == 0.0))
      return FeatureProblem{f, "is out of range"};
    if (i < out.size()) out[i] = v;
  }
  return std::nullopt;
}

}  // namespace rtls::nlos
