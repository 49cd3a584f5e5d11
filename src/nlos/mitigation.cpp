#include "rtls/nlos/mitigation.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace rtls::nlos {
namespace {

constexpr size_t kMax = static_cast<size_t>(kMaxMeasurements);

double& value_of(RangeMeas& m) { return m.range; }
double& value_of(TdoaMeas& m) { return m.ddiff; }

bool not_los(const Judgement& j) { return j.known && j.cls != ChannelClass::kLos; }

// Algorithm 2 over the first n judgements (unknown ones count as LOS: nothing is known against them),
// applied to the information weights as (w_i / w_max)².
template <class K>
void weight_by_class(std::span<K> list, std::span<const Judgement> j, const ClassWeighting& w,
                     MitigationSummary& s) {
  const size_t n = std::min({list.size(), j.size(), kMax});
  std::array<ChannelClass, kMax> classes{};
  for (size_t i = 0; i < n; ++i) classes[i] = j[i].known ? j[i].cls : ChannelClass::kLos;
  std::array<double, kMax> row{};
  class_weights(std::span(classes.data(), n), std::span(row.data(), n), w);
  const double top =
      n > 0 ? *std::max_element(row.begin(), row.begin() + static_cast<std::ptrdiff_t>(n)) : 1.0;
  for (size_t i = 0; i < n; ++i) {
    const double f = std::pow(row[i] / top, 2);
    if (f < 1.0) ++s.down_weighted;
    list[i].weight *= f;
  }
}

template <class K>
void scale_by_probability(std::span<K> list, std::span<const Judgement> j, double sigma_factor,
                          MitigationSummary& s) {
  const double wide = sigma_factor * sigma_factor;
  for (size_t i = 0; i < std::min(list.size(), j.size()); ++i) {
    if (!j[i].known) continue;
    const double p_los = std::clamp(j[i].p[0], 0.0, 1.0);
    const double f = 1.0 / (p_los + (1.0 - p_los) * wide);
    if (j[i].cls != ChannelClass::kLos) ++s.down_weighted;  // every σ grows a little; count the judged
    list[i].weight *= f;
  }
}

template <class K>
MitigationSummary apply(std::vector<K>& list, std::span<const Judgement> judged, const MitigationOptions& o) {
  MitigationSummary s;
  const size_t n = std::min({list.size(), judged.size(), kMax});
  std::array<Judgement, kMax> j{};
  std::copy(judged.begin(), judged.begin() + static_cast<std::ptrdiff_t>(n), j.begin());
  for (size_t i = 0; i < n; ++i) {
    s.judged += j[i].known;
    s.nlos += j[i].known && j[i].cls == ChannelClass::kNlos;
    s.mp += j[i].known && j[i].cls == ChannelClass::kMp;
  }
  size_t m = n;
  switch (o.mode) {
    case Mitigation::kNone:
      return s;
    case Mitigation::kScale:
      scale_by_probability(std::span(list.data(), n), std::span(j.data(), n), o.sigma_factor, s);
      return s;
    case Mitigation::kExclude: {
      // The least probably LOS go first, while enough measurements remain.
      std::array<size_t, kMax> order{};
      size_t candidates = 0;
      for (size_t i = 0; i < n; ++i)
        if (not_los(j[i])) order[candidates++] = i;
      std::sort(
          order.begin(), order.begin() + static_cast<std::ptrdiff_t>(candidates),
          [&](size_t a, size_t b) { return j[a].p[0] < j[b].p[0] || (j[a].p[0] == j[b].p[0] && a < b); });
      const size_t keep_at_least = static_cast<size_t>(std::max(o.min_measurements, 0));
      const size_t drop = std::min(candidates, list.size() > keep_at_least ? list.size() - keep_at_least : 0);
      std::array<bool, kMax> gone{};
      for (size_t k = 0; k < drop; ++k) gone[order[k]] = true;
      size_t out = 0;
      for (size_t i = 0; i < n; ++i)
        if (!gone[i]) {
          list[out] = list[i];
          j[out++] = j[i];
        }
      list.erase(list.begin() + static_cast<std::ptrdiff_t>(out),
                 list.begin() + static_cast<std::ptrdiff_t>(n));
      s.excluded = static_cast<int>(drop);
      m = out;
      break;
    }
    case Mitigation::kCorrect:
      for (size_t i = 0; i < n; ++i)
        if (j[i].known && std::isfinite(j[i].bias)) {
          value_of(list[i]) -= j[i].bias;
          ++s.corrected;
          j[i].cls = ChannelClass::kLos;  // corrected: what remains is weighted as LOS
        }
      break;
    case Mitigation::kWeight:
      break;
  }
  weight_by_class(std::span(list.data(), m), std::span(j.data(), m), o.weighting, s);
  return s;
}

}  // namespace

std::string_view mitigation_name(Mitigation m) {
  switch (m) {
    case Mitigation::kNone:
      return "none";
    case Mitigation::kWeight:
      return "weight";
    case Mitigation::kScale:
      return "scale";
    case Mitigation::kExclude:
      return "exclude";
    case Mitigation::kCorrect:
      return "correct";
  }
  return "?";
}

std::optional<Mitigation> mitigation_by_name(std::string_view name) {
  for (Mitigation m : {Mitigation::kNone, Mitigation::kWeight, Mitigation::kScale, Mitigation::kExclude,
                       Mitigation::kCorrect})
    if (name == mitigation_name(m)) return m;
  return std::nullopt;
}

Judgement judge(const Classifier& model, const ChannelReading& r, std::optional<FeatureProblem>* problem) {
  Judgement j;
  const ModelInfo& info = model.info();
  std::array<double, kFeatureCount> f{};
  const auto bad = extract_features(r, info.features, f, info.power_constant);
  if (problem != nullptr) *problem = bad;
  if (bad) return j;
  j.known = true;
  j.cls = model.classify(std::span(f.data(), info.features.size()), &j.p);
  return j;
}

Judgement combine_tdoa(const Judgement& a, const Judgement& b) {
  Judgement out;
  out.known = a.known && b.known;
  if (!out.known) return out;
  const double los = a.p[0] * b.p[0];
  const double mp = 1.0 - (1.0 - a.p[2]) * (1.0 - b.p[2]);
  out.p = {los, std::max(0.0, 1.0 - los - mp), mp};
  out.cls = a.cls == ChannelClass::kLos && b.cls == ChannelClass::kLos     ? ChannelClass::kLos
            : a.cls == ChannelClass::kNlos || b.cls == ChannelClass::kNlos ? ChannelClass::kNlos
                                                                           : ChannelClass::kMp;
  out.bias = b.bias - a.bias;
  return out;
}

MitigationSummary& MitigationSummary::operator+=(const MitigationSummary& o) {
  judged += o.judged;
  nlos += o.nlos;
  mp += o.mp;
  down_weighted += o.down_weighted;
  excluded += o.excluded;
  corrected += o.corrected;
  return *this;
}

MitigationSummary mitigate(std::vector<RangeMeas>& list, std::span<const Judgement> j,
                           const MitigationOptions& o) {
  return apply(list, j, o);
}
MitigationSummary mitigate(std::vector<TdoaMeas>& list, std::span<const Judgement> j,
                           const MitigationOptions& o) {
  return apply(list, j, o);
}

}  // namespace rtls::nlos
