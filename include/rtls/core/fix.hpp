// A position fix and the way it was made. Every fix carries its covariance and provenance: method,
// measurements used, residual, iterations and flags (docs/formats.md lists the flag names).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/core/types.hpp"

namespace rtls {

enum class Method : uint8_t {
  kTrilateration,
  kLs,           ///< linear LS multilateration, reference-differenced
  kLsCentred,    ///< linear LS multilateration, differenced against the mean equation
  kWls,          ///< weighted linear LS multilateration (correct covariance of the differenced system)
  kGn,           ///< Gauss–Newton ("Taylor series") on any mix of measurements
  kLm,           ///< Levenberg–Marquardt on any mix of measurements
  kRobust,       ///< IRLS with a Huber / Cauchy / Tukey loss
  kChan,         ///< two-step WLS TDOA (M ≥ 5 in 3D); minimal-case closed form for M = 4
  kTdoaClosed,   ///< the quadratic closed form for four anchors in 3D (three in 2D)
  kAoaMidpoint,  ///< midpoint of the common perpendicular of two AoA rays
  kAoaLs,        ///< least-squares point closest to N AoA rays
  kHybrid,       ///< LM on AoA + TDOA (+ ranges), the AoA paper's reference engine
  kKf,           ///< tracking: linear KF smoothing one-shot fixes (track/tracker.hpp)
  kEkf,          ///< tracking: EKF on the raw measurements
  kUkf,          ///< tracking: UKF on the raw measurements
  kConsensus,    ///< robust fits to subsets of anchors scored over all measurements (solve/consensus)
};

/// CLI / file name of a method ("gn", "aoa-midpoint", ...).
std::string_view method_name(Method m);
std::optional<Method> method_from_name(std::string_view name);
/// All method names, for help texts.
std::vector<std::string_view> method_names();

/// Bit flags on a fix. Written as names joined by '|' (empty = clean fix).
namespace fix_flag {
inline constexpr uint32_t kAmbiguous = 1u
                                       << 0;  ///< two admissible solutions; the rule of the method chose one
inline constexpr uint32_t kFixedHeight = 1u << 1;   ///< 2D mode: z was fixed, not estimated
inline constexpr uint32_t kNotConverged = 1u << 2;  ///< iteration limit reached before the tolerance
inline constexpr uint32_t kWeakGeometry = 1u << 3;  ///< a direction is poorly observable (see weak direction)
inline constexpr uint32_t kOutliers = 1u << 4;  ///< the robust loss down-weighted at least one measurement
inline constexpr uint32_t kClamped = 1u << 5;   ///< a negative square-root argument (noise) was clamped to 0
inline constexpr uint32_t kFallback = 1u << 6;  ///< the method fell back to another (e.g. chan → closed form)
inline constexpr uint32_t kHighResidual = 1u << 7;  ///< normalised residual far above its expectation
inline constexpr uint32_t kOutsideHull = 1u << 8;   ///< the fix lies outside the anchors' bounding box
inline constexpr uint32_t kGated = 1u << 9;         ///< tracking: the gate rejected at least one measurement
inline constexpr uint32_t kCoasted = 1u << 10;      ///< tracking: no measurement accepted, prediction only
inline constexpr uint32_t kReinitialised = 1u << 11;  ///< tracking: re-initialised from a one-shot fix
inline constexpr uint32_t kGateOpen = 1u << 12;   ///< tracking: gate open (re-converging after rejections)
inline constexpr uint32_t kDiverged = 1u << 13;   ///< tracking: divergence detected (NIS / outlier window)
inline constexpr uint32_t kDuplicate = 1u << 14;  ///< tracking: duplicated measurements were dropped
inline constexpr uint32_t kSmoothed = 1u << 15;   ///< tracking: smoothed offline (RTS) from the whole log
inline constexpr uint32_t kNlos = 1u << 16;       ///< measurements judged NLOS / multipath were mitigated
/// tracking: the track (re)started from a one-shot fix that the following epochs have not confirmed yet
inline constexpr uint32_t kUnconfirmed = 1u << 17;
/// Flags that tell a user not to trust the position as usual (rtls eval counts large errors of fixes
/// without any of them as "unflagged"): routine flags such as gated, outliers or smoothed are not.
inline constexpr uint32_t kSuspect = kAmbiguous | kNotConverged | kWeakGeometry | kHighResidual |
                                     kOutsideHull | kCoasted | kReinitialised | kGateOpen | kDiverged |
                                     kUnconfirmed;
}  // namespace fix_flag

std::string flags_to_string(uint32_t flags);
/// Parses names joined by '|' (or a decimal integer); unknown names give std::nullopt.
std::optional<uint32_t> flags_from_string(std::string_view text);

/// One anchor link of a fix as the pipeline's NLOS model judged it (engine/channel_stage.hpp).
struct LinkJudgement {
  std::string anchor;
  uint8_t channel = 0;  ///< 0 LOS, 1 NLOS, 2 multipath (the order of nlos::ChannelClass)
  double p_los = 1.0;   ///< the model's probability that the link is LOS
};
/// "los", "nlos", "mp" (the names of the wire and of docs/formats.md).
std::string_view link_channel_name(uint8_t channel);

/// What NLOS identification did to the measurements of a fix; all zero (and no links) when the
/// pipeline runs none.
struct FixChannel {
  int judged = 0;               ///< measurements whose links were classified
  int nlos = 0, mp = 0;         ///< of those, judged NLOS / multipath
  int down_weighted = 0;        ///< whose weight fell
  int excluded = 0;             ///< removed before solving
  int corrected = 0;            ///< whose value the range-error model corrected
  int without_diagnostics = 0;  ///< links the source sent no diagnostics for
  std::vector<LinkJudgement> links;
  bool empty() const { return judged == 0 && without_diagnostics == 0 && links.empty(); }
};

/// One position estimate of one tag.
struct Fix {
  double t = 0.0;
  std::string tag;
  Vec3 p = nan_vec3();
  Mat3 cov = nan_mat3();  ///< m², full 3×3; z row/column 0 in fixed-height mode
  Method method = Method::kGn;
  int n_meas = 0;          ///< measurements used
  double residual = kNaN;  ///< RMS of the (unweighted) residuals, in the measurements' units
  int iterations = 0;
  uint32_t flags = 0;
  std::vector<std::string> anchors;  ///< ids of the anchors whose measurements were used
  FixChannel channel;                ///< NLOS identification's account of the measurements
};

}  // namespace rtls
