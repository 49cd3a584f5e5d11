// What the engine does with a measurement judged NLOS or multipath (nlos-identification.md §5):
//   weight   the dissertation's Algorithms 1/2 (class_weights.hpp): row weights w_i, applied as
//            σ_i = σ · w_LOS / w_i, so LOS measurements keep their σ;
//   scale    probability-scaled noise (for the filters): the variance of the two-component mixture,
//            σ² · (p_LOS + (1 − p_LOS) · f²), so σ grows from σ (surely LOS) to f·σ (surely not);
//   exclude  drop what is not LOS while at least `min_measurements` remain; the rest are weighted;
//   correct  subtract the bias the range-error regression predicts, then weight what has none.
// Every mode only changes the measurement records' `weight` (and, for correct, their value), so
// every solver and filter honours it without knowing about NLOS. Allocation-free.
#pragma once

#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "rtls/core/measurement.hpp"
#include "rtls/nlos/channel_class.hpp"
#include "rtls/nlos/class_weights.hpp"
#include "rtls/nlos/classifier.hpp"

namespace rtls::nlos {

enum class Mitigation : uint8_t { kNone, kWeight, kScale, kExclude, kCorrect };
std::string_view mitigation_name(Mitigation m);  ///< "none", "weight", "scale", "exclude", "correct"
std::optional<Mitigation> mitigation_by_name(std::string_view name);

/// The channel of one measurement as a classifier judged it.
struct Judgement {
  bool known = false;  ///< false: no diagnostics (or unusable ones); the measurement is left alone
  ChannelClass cls = ChannelClass::kLos;
  ClassProbabilities p{1.0, 0.0, 0.0};
  double bias = kNaN;  ///< m the path is predicted too long (range-error regression); NaN = none
};

/// Classifies one reading for mitigation, without allocating: known = false, and the problem if
/// `problem` is given, when the model cannot read it.
Judgement judge(const Classifier& model, const ChannelReading& r,
                std::optional<FeatureProblem>* problem = nullptr);

/// A TDOA |p − B| − |p − A| through two links: LOS only if both are; its bias is bias_B − bias_A.
Judgement combine_tdoa(const Judgement& a, const Judgement& b);

struct MitigationOptions {
  Mitigation mode = Mitigation::kWeight;
  ClassWeighting weighting;    ///< α_N, α_M of Algorithm 2 (weight, and the rest of exclude/correct)
  double sigma_factor = 10.0;  ///< scale: σ of a measurement surely not LOS, in multiples of σ
  int min_measurements = 4;    ///< exclude never leaves fewer (a 3-D fix from ranges needs 4)
};

/// What a mitigation did to one epoch's list (the counts of a fix's flags and of the server).
struct MitigationSummary {
  int judged = 0;         ///< measurements with a known judgement
  int nlos = 0;           ///< judged NLOS
  int mp = 0;             ///< judged multipath
  int down_weighted = 0;  ///< whose weight fell (scale: judged not LOS; every σ grows a little)
  int excluded = 0;       ///< removed from the list
  int corrected = 0;      ///< whose value was corrected by a predicted bias
  MitigationSummary& operator+=(const MitigationSummary& o);
};

/// Applies the mitigation to one list of ranges or TDOAs, judged one to one (j.size() == list.size()).
/// Excluded measurements are erased (vector::erase: no allocation).
MitigationSummary mitigate(std::vector<RangeMeas>& list, std::span<const Judgement> j,
                           const MitigationOptions& options);
MitigationSummary mitigate(std::vector<TdoaMeas>& list, std::span<const Judgement> j,
                           const MitigationOptions& options);

}  // namespace rtls::nlos
