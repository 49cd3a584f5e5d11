// Classifier features from DW1000-style receive diagnostics (nlos-identification.md §3): the 12 of
// the dissertation, named and ordered as the columns of the Bielefeld table, computed the way that
// table computes them. The two power levels (eqs. 5.1, 5.2) and their difference (5.3):
//   FP = 10·log10((F1² + F2² + F3²) / N²) − A      RX = 10·log10(C · 2¹⁷ / N²) − A      diff = RX − FP
// A is 121.74 (PRF 64 MHz) or 113.77 (16 MHz; the dissertation's 133.77 is a typo). The public table
// uses 121.74 although its radios ran at 16 MHz, so a model trained on it needs A = 121.74: that is
// the default here (kDatasetPowerConstant), and the difference does not depend on A at all. The
// table's columns RSS_CIR and RSS_FP are swapped against their names: RSS_CIR holds FP and RSS_FP
// holds RX; the ids below are named for what they hold (fp_level, rx_level).
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/core/rx_diagnostics.hpp"
#include "rtls/core/types.hpp"

namespace rtls::nlos {

/// What the radio reports next to one range (raw register values; NaN = not reported).
struct ChannelReading {
  double dist = kNaN;       ///< m, the range itself
  double fp_index = kNaN;   ///< FP_INDEX, raw 10.6 fixed point (the table's `FP`)
  double fp_ampl1 = kNaN;   ///< F1
  double fp_ampl2 = kNaN;   ///< F2
  double fp_ampl3 = kNaN;   ///< F3
  double cir_power = kNaN;  ///< C, CIR_PWR
  double std_noise = kNaN;  ///< STD_NOISE
  double max_noise = kNaN;  ///< LDE_THRESH (the driver's maxNoise)
  double rxpacc = kNaN;     ///< N, preamble accumulation count (no SFD correction, as the table)
  // What a Crazyflie/LPS tag logs per anchor packet instead of the registers (UTIL dataset):
  double snr = kNaN;        ///< the DW1000's signal-to-noise estimate, linear ratio
  double power_dif = kNaN;  ///< dB, received minus first-path power as the radio computes it (may be < 0)
};

/// The registers of a receive-diagnostics record (the simulator's, or a live radio's) with the
/// range they came with (NaN for a TDOA reception); FP_INDEX and LDE_THRESH are not in it.
ChannelReading reading_of(const RxDiagnostics& d, double dist = kNaN);
/// The registers the live ingest carried for one link (all of ChannelReading but the range).
ChannelReading reading_of(const LinkDiagnostics& d, double dist = kNaN);

/// The DW1000 constant A of eqs. 5.1/5.2 by PRF (MHz): 16 → 113.77, 64 → 121.74; nullopt otherwise.
std::optional<double> power_constant(int prf_mhz);
/// A of the public Bielefeld table (§3.2), the default for models trained on it.
inline constexpr double kDatasetPowerConstant = 121.74;

/// First-path and received power levels (dBm) and their difference (dB) of a reading.
struct PowerLevels {
  double fp = kNaN;
  double rx = kNaN;
  double diff() const { return rx - fp; }
};
/// NaN levels if F1..F3, C or N are missing, N ≤ 0, or the powers are not positive.
PowerLevels power_levels(const ChannelReading& r, double a = kDatasetPowerConstant);

/// The 12 features in the order of the Bielefeld table's columns, then the two of a UTIL tag log.
enum class Feature : uint8_t {
  kDist,
  kFpIndex,
  kFpAmpl1,
  kFpAmpl2,
  kFpAmpl3,
  kCirPower,
  kStdNoise,
  kMaxNoise,
  kRxpacc,
  kFpLevel,
  kRxLevel,
  kPowerDiff,
  kSnr,
  kPowerDif,
};
inline constexpr int kFeatureCount = 14;       ///< every feature; a model reads at most this many
inline constexpr int kTableFeatureCount = 12;  ///< the Bielefeld table's (`all`)

/// The eleven features a reading holds (the three levels are derived from them).
inline constexpr std::array<Feature, 11> kRegisterFeatures{
    Feature::kDist,    Feature::kFpIndex,  Feature::kFpAmpl1,  Feature::kFpAmpl2,
    Feature::kFpAmpl3, Feature::kCirPower, Feature::kStdNoise, Feature::kMaxNoise,
    Feature::kRxpacc,  Feature::kSnr,      Feature::kPowerDif};
/// The field of a register feature in a reading; nullptr for a derived level.
double* register_field(ChannelReading& r, Feature f);
inline const double* register_field(const ChannelReading& r, Feature f) {
  return register_field(const_cast<ChannelReading&>(r), f);
}

/// The name of a feature as the Bielefeld table's header writes it (`Dist`, `FP`, …, `RSS_CIR` for
/// the FP level, `RSS_FP` for the RX level, `powerDiff`).
std::string_view column_name(Feature f);
/// Our name of a feature (`dist`, `fp_index`, …, `fp_level`, `rx_level`, `power_diff`).
std::string_view feature_name(Feature f);
/// A feature by either name; nullopt if neither matches.
std::optional<Feature> feature_by_name(std::string_view name);

/// An ordered selection of features: what a model was trained on.
using FeatureList = std::vector<Feature>;
/// The Bielefeld table's 12, in its order.
FeatureList all_features();
/// The UTIL tag's two: snr, power_dif.
FeatureList util_features();
/// The public scripts' three: Dist, FPAmp1, CIR.
FeatureList script_features();
/// Parses a comma-separated list of feature names, or `all` / `script` / `util`; throws std::invalid_argument
/// naming the unknown or repeated entry.
FeatureList parse_feature_list(std::string_view text);
std::string format_feature_list(const FeatureList& list);

/// Value of one feature of a reading (NaN where its inputs are missing).
double feature_value(const ChannelReading& r, Feature f, double a = kDatasetPowerConstant);

/// Why a reading cannot be classified: which feature and what is wrong with it.
struct FeatureProblem {
  Feature feature = Feature::kDist;
  const char* what = "";  ///< "is missing", "is not finite", "is out of range"
};
/// "feature fp_ampl1 is out of range" (for error messages; allocates).
std::string describe(const FeatureProblem& p);

/// Fills out[i] = feature list[i] of r (out.size() ≥ list.size()), without allocating. Returns the
/// first feature that is missing, not finite or out of its domain (a range ≤ 0, negative amplitudes,
/// noise or CIR power, N ≤ 0, levels of a non-positive power): a classifier must not see it.
std::optional<FeatureProblem> extract_features(const ChannelReading& r, const FeatureList& list,
                                               std::span<double> out, double a = kDatasetPowerConstant);

}  // namespace rtls::nlos
