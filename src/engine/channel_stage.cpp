#include "rtls/engine/channel_stage.hpp"

#include <fmt/format.h>

#include <array>
#include <functional>

#include "rtls/nlos/features.hpp"

namespace rtls::engine {

size_t ChannelStage::KeyHash::operator()(const Key& k) const {
  const size_t h = std::hash<std::string>()(k.tag);
  return h ^ (std::hash<double>()(k.t) * 31u) ^ (static_cast<size_t>(k.anchor) * 0x9e3779b97f4a7c15ull);
}

std::string ChannelTotals::summary() const {
  std::string s = fmt::format(
      "NLOS: {} measurements judged ({} NLOS, {} MP), {} down-weighted, {} excluded, {} corrected in {} of "
      "{} "
      "epochs",
      measurements.judged, measurements.nlos, measurements.mp, measurements.down_weighted,
      measurements.excluded, measurements.corrected, epochs_mitigated, epochs);
  if (without_diagnostics > 0) s += fmt::format("; {} without diagnostics", without_diagnostics);
  if (unreadable > 0) s += fmt::format("; {} unreadable (first: {})", unreadable, first_unreadable);
  return s;
}

ChannelStage::ChannelStage(std::unique_ptr<nlos::Classifier> model, const nlos::MitigationOptions& options,
                           const AnchorSet& anchors, std::unique_ptr<nlos::RangeErrorModel> bias)
    : model_(std::move(model)), bias_(std::move(bias)), options_(options), anchors_(anchors) {
  judged_.reserve(kMaxMeasurements);
}

bool ChannelStage::add(const RxDiagnostics& d) {
  const auto a = anchors_.find(d.anchor);
  if (!a) return false;
  readings_[Key{d.tag, d.t, *a}] = d;
  return true;
}

nlos::Judgement ChannelStage::judge(const Epoch& e, int anchor, double dist) {
  nlos::Judgement j;
  const auto it = readings_.find(Key{e.tag, e.t, anchor});
  if (it == readings_.end()) {
    ++totals_.without_diagnostics;
    return j;
  }
  const nlos::ChannelReading reading = nlos::reading_of(it->second, dist);
  std::optional<nlos::FeatureProblem> problem;
  j = nlos::judge(*model_, reading, &problem);
  if (problem) {
    if (totals_.unreadable++ == 0)
      totals_.first_unreadable =
          fmt::format("tag {} anchor {} t={}: {}", e.tag, anchors_[anchor].id, e.t, nlos::describe(*problem));
    return j;
  }
  if (bias_ && j.cls != nlos::ChannelClass::kLos) {
    const nlos::ModelInfo& b = bias_->info();
    std::array<double, nlos::kFeatureCount> f{};
    if (!nlos::extract_features(reading, b.features, f, b.power_constant))
      j.bias = bias_->predict(std::span(f.data(), b.features.size()));
  }
  return j;
}

nlos::MitigationSummary ChannelStage::apply(Epoch& e) {
  ++totals_.epochs;
  nlos::MitigationSummary s;
  judged_.clear();
  for (const RangeMeas& r : e.ranges) judged_.push_back(judge(e, r.anchor, r.range));
  s += nlos::mitigate(e.ranges, judged_, options_);
  judged_.clear();
  for (const TdoaMeas& d : e.tdoas)
    judged_.push_back(nlos::combine_tdoa(judge(e, d.anchor_a, kNaN), judge(e, d.anchor_b, kNaN)));
  s += nlos::mitigate(e.tdoas, judged_, options_);
  if (s.down_weighted + s.excluded + s.corrected > 0) ++totals_.epochs_mitigated;
  totals_.measurements += s;
  return s;
}

}  // namespace rtls::engine
