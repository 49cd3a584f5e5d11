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

ChannelStage::ChannelStage(std::shared_ptr<const nlos::Classifier> model,
                           const nlos::MitigationOptions& options, const AnchorSet& anchors,
                           std::shared_ptr<const nlos::RangeErrorModel> bias)
    : model_(std::move(model)), bias_(std::move(bias)), options_(options), anchors_(anchors) {
  judged_.reserve(kMaxMeasurements);
  links_.reserve(2 * kMaxMeasurements);
}

bool ChannelStage::add(const RxDiagnostics& d) {
  const auto a = anchors_.find(d.anchor);
  if (!a) return false;
  readings_[Key{d.tag, d.t, *a}] = d;
  return true;
}

nlos::Judgement ChannelStage::judge(const Epoch& e, int anchor, double dist) {
  nlos::Judgement j;
  nlos::ChannelReading reading;
  if (const LinkDiagnostics* d = e.diagnostics_of(anchor)) {
    reading = nlos::reading_of(*d, dist);
  } else {
    const auto it = readings_.empty() ? readings_.end() : readings_.find(Key{e.tag, e.t, anchor});
    if (it == readings_.end()) {
      ++totals_.without_diagnostics;
      ++last_without_;
      return j;
    }
    reading = nlos::reading_of(it->second, dist);
  }
  std::optional<nlos::FeatureProblem> problem;
  j = nlos::judge(*model_, reading, &problem);
  if (problem) {
    ++last_unreadable_;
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

nlos::Judgement ChannelStage::judge_link(const Epoch& e, int anchor) {
  for (const auto& [a, j] : links_)
    if (a == anchor) return j;
  const nlos::Judgement j = judge(e, anchor, kNaN);
  links_.emplace_back(anchor, j);
  return j;
}

nlos::MitigationSummary ChannelStage::apply(Epoch& e) {
  ++totals_.epochs;
  nlos::MitigationSummary s;
  links_.clear();
  last_without_ = last_unreadable_ = 0;
  judged_.clear();
  for (const RangeMeas& r : e.ranges) {
    judged_.push_back(judge(e, r.anchor, r.range));
    links_.emplace_back(r.anchor, judged_.back());
  }
  s += nlos::mitigate(e.ranges, judged_, options_);
  judged_.clear();
  for (const TdoaMeas& d : e.tdoas)
    judged_.push_back(nlos::combine_tdoa(judge_link(e, d.anchor_a), judge_link(e, d.anchor_b)));
  s += nlos::mitigate(e.tdoas, judged_, options_);
  if (s.down_weighted + s.excluded + s.corrected > 0) ++totals_.epochs_mitigated;
  totals_.measurements += s;
  last_ = s;
  return s;
}

void ChannelStage::describe(Fix& fix) const {
  FixChannel& c = fix.channel;
  c.judged = last_.judged;
  c.nlos = last_.nlos;
  c.mp = last_.mp;
  c.down_weighted = last_.down_weighted;
  c.excluded = last_.excluded;
  c.corrected = last_.corrected;
  c.without_diagnostics = last_without_;
  c.links.clear();
  for (const auto& [anchor, j] : links_) {
    if (!j.known || anchor < 0 || anchor >= anchors_.size()) continue;
    c.links.push_back({anchors_[anchor].id, static_cast<uint8_t>(j.cls), j.p[0]});
  }
  if (last_.down_weighted + last_.excluded + last_.corrected > 0) fix.flags |= fix_flag::kNlos;
}

static_assert(static_cast<int>(nlos::ChannelClass::kLos) == 0 &&
                  static_cast<int>(nlos::ChannelClass::kNlos) == 1 &&
                  static_cast<int>(nlos::ChannelClass::kMp) == 2,
              "LinkJudgement::channel uses the order of nlos::ChannelClass");

}  // namespace rtls::engine
