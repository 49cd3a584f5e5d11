#include "rtls/engine/pipeline.hpp"

#include "rtls/engine/one_shot.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls::engine {

bool tag_matches(std::string_view pattern, std::string_view tag) {
  if (pattern == "*") return true;
  if (!pattern.empty() && pattern.back() == '*')
    return tag.starts_with(pattern.substr(0, pattern.size() - 1));
  return pattern == tag;
}

int match_pipeline(std::span<const PipelineSpec> specs, std::string_view tag) {
  for (size_t i = 0; i < specs.size(); ++i)
    for (const auto& p : specs[i].tags)
      if (tag_matches(p, tag)) return static_cast<int>(i);
  return -1;
}

const char* pipeline_event_name(PipelineEvent e) {
  switch (e) {
    case PipelineEvent::kFix:
      return "fix";
    case PipelineEvent::kSolveFailed:
      return "solve_failed";
    case PipelineEvent::kRejected:
      return "rejected";
    case PipelineEvent::kWaiting:
      return "waiting";
    case PipelineEvent::kSkipped:
      return "skipped";
    case PipelineEvent::kDelayed:
      return "delayed";
  }
  return "?";
}

TagPipeline::TagPipeline(const PipelineSpec& spec, const AnchorSet& anchors)
    : spec_(spec), anchors_(anchors) {
  if (spec.filter) {
    track::TrackerOptions o = spec.tracker;
    o.filter = *spec.filter;
    o.solve = spec.solve;
    o.init_method = spec.solver;
    if (o.filter == track::FilterKind::kKf) o.pre_method = spec.solver;
    if (o.smooth_lag > 0) {
      o.record_steps = true;
      lag_.emplace(o);
    }
    tracker_.emplace(o, anchors);
  }
  if (spec.nlos.model) channel_.emplace(spec.nlos.model, spec.nlos.mitigation, anchors, spec.nlos.bias);
}

PipelineEvent TagPipeline::process(const Epoch& epoch, Fix& fix, const char*& message) {
  PipelineEvent e;
  if (!channel_) {
    e = solve_epoch(epoch, fix, message);
  } else {
    work_.t = epoch.t;
    work_.tag = epoch.tag;
    for_each_kind(work_, epoch, [](auto& into, const auto& from) { into.assign(from.begin(), from.end()); });
    work_.diagnostics.assign(epoch.diagnostics.begin(), epoch.diagnostics.end());
    channel_->apply(work_);
    e = solve_epoch(work_, fix, message);
    if (e == PipelineEvent::kFix) channel_->describe(fix);
  }
  if (e != PipelineEvent::kFix || !lag_) return e;
  ready_.clear();
  next_ = 0;
  lag_->push(fix, *tracker_, ready_);
  if (!next_ready(fix)) {
    message = "held for fixed-lag smoothing";
    return PipelineEvent::kDelayed;
  }
  return PipelineEvent::kFix;
}

bool TagPipeline::next_ready(Fix& fix) {
  if (next_ >= ready_.size()) return false;
  fix = std::move(ready_[next_++]);
  return true;
}

bool TagPipeline::flush() {
  if (!lag_ || lag_->held() == 0) return false;
  ready_.clear();
  next_ = 0;
  lag_->flush(*tracker_, ready_);
  return !ready_.empty();
}

PipelineEvent TagPipeline::solve_epoch(const Epoch& epoch, Fix& fix, const char*& message) {
  if (tracker_) {
    track::TrackOutput out = tracker_->process(epoch);
    if (out.event == track::TrackEvent::kFix) {
      fix = std::move(out.fix);
      return PipelineEvent::kFix;
    }
    message = out.message;
    return out.event == track::TrackEvent::kWaitingForInit ? PipelineEvent::kWaiting
                                                           : PipelineEvent::kSkipped;
  }
  const SolveResult r = solve(spec_.solver, anchors_, epoch.view(), spec_.solve);
  if (!r.ok()) {
    message = status_name(r.status);
    return PipelineEvent::kSolveFailed;
  }
  if (spec_.max_residual > 0.0 && !(r.residual_rms <= spec_.max_residual)) {
    message = "residual above max_residual";
    return PipelineEvent::kRejected;
  }
  fix = make_fix(epoch, r, spec_.solver, anchors_);
  return PipelineEvent::kFix;
}

}  // namespace rtls::engine
