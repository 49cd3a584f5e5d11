// NLOS identification and mitigation between epoch assembly and the solver or filter: each range
// (and each link of a TDOA) whose receive diagnostics are known is classified by a channel model
// (nlos/classifier.hpp) and the epoch is mitigated (nlos/mitigation.hpp) before it is solved. The
// diagnostics come with the epoch (Epoch::diagnostics: the live ingest) or, offline, from a file (the
// simulator's diagnostics.csv, or a radio's log in that format) indexed by tag, time and anchor. A
// measurement without diagnostics, or with a feature the model cannot read, is left alone and counted.
// The models are shared and only read (every library's prediction is reentrant), so one model serves
// the stages of every tag on every worker; a stage itself belongs to one tag on one thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/fix.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/core/rx_diagnostics.hpp"
#include "rtls/nlos/classifier.hpp"
#include "rtls/nlos/mitigation.hpp"
#include "rtls/nlos/range_error.hpp"

namespace rtls::engine {

/// What the stage did over a run.
struct ChannelTotals {
  uint64_t epochs = 0;
  uint64_t epochs_mitigated = 0;     ///< epochs in which at least one measurement was down-weighted,
                                     ///< excluded or corrected
  uint64_t without_diagnostics = 0;  ///< measurements with no diagnostics record
  uint64_t unreadable = 0;           ///< records with a feature the model cannot use
  std::string first_unreadable;      ///< e.g. "tag T1 anchor A3 t=1.5: feature fp_ampl1 is missing"
  nlos::MitigationSummary measurements;
  std::string summary() const;  ///< one line for a command's report
};

class ChannelStage {
 public:
  /// `bias`: a range-error model; a measurement judged not LOS then gets its predicted bias (used by
  /// Mitigation::kCorrect).
  ChannelStage(std::shared_ptr<const nlos::Classifier> model, const nlos::MitigationOptions& options,
               const AnchorSet& anchors, std::shared_ptr<const nlos::RangeErrorModel> bias = nullptr);

  /// Offline: one diagnostics record; its anchor id must be in the anchor set (false if not).
  bool add(const RxDiagnostics& d);
  size_t records() const { return readings_.size(); }

  /// Judges every range and TDOA of the epoch and mitigates them. Returns this epoch's summary.
  nlos::MitigationSummary apply(Epoch& epoch);
  /// The account of the last applied epoch on its fix: fix.channel (counts and the class of every
  /// judged link) and the kNlos flag when something was down-weighted, excluded or corrected.
  void describe(Fix& fix) const;
  /// Of the last applied epoch: links without diagnostics, and readings the model could not use.
  const nlos::MitigationSummary& last() const { return last_; }
  int last_without_diagnostics() const { return last_without_; }
  int last_unreadable() const { return last_unreadable_; }

  const ChannelTotals& totals() const { return totals_; }
  const nlos::Classifier& model() const { return *model_; }
  const nlos::MitigationOptions& options() const { return options_; }

 private:
  struct Key {
    std::string tag;
    double t;
    int anchor;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  nlos::Judgement judge(const Epoch& e, int anchor, double dist);
  /// A TDOA link: judged once per epoch (the reference anchor is in every pair).
  nlos::Judgement judge_link(const Epoch& e, int anchor);

  std::shared_ptr<const nlos::Classifier> model_;
  std::shared_ptr<const nlos::RangeErrorModel> bias_;
  nlos::MitigationOptions options_;
  const AnchorSet& anchors_;
  std::unordered_map<Key, RxDiagnostics, KeyHash> readings_;
  std::vector<nlos::Judgement> judged_;
  std::vector<std::pair<int, nlos::Judgement>> links_;  // anchor → judgement, this epoch
  nlos::MitigationSummary last_;
  int last_without_ = 0, last_unreadable_ = 0;
  ChannelTotals totals_;
};

}  // namespace rtls::engine
