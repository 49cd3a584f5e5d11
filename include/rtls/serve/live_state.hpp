// What the server knows now: the latest fix of every tag with its floor, update rate and latency,
// the motion state behind the alerts, and when every anchor was last heard. Written by the worker
// threads (one fix at a time, striped locks so that workers rarely meet), read by REST, the web view
// and the alert timer.
//
// Alerts run on site time — the newest fix time seen — so that a replay at 10× raises them 10× sooner
// in wall time, exactly as the recording would have:
//   no_motion  the tag's fixes stayed within no_motion_radius of one point for no_motion_after s
//   lost       no fix of the tag for lost_after s
// Each tag keeps the site time at which one of them could next start, in an ordered index, so an
// evaluation touches only the tags that are due and the ones whose fixes ended an alert: its cost
// follows what changed, not how many tags there are.
#pragma once

#include <array>
#include <atomic>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rtls/core/fix.hpp"
#include "rtls/serve/config.hpp"
#include "rtls/serve/history.hpp"
#include "rtls/serve/latency.hpp"
#include "rtls/serve/site.hpp"

namespace rtls::serve {

struct TagSnapshot {
  Fix fix;
  int floor = -1;
  double last_seen = 0.0;  ///< unix time of the latest fix's publication
  double rate = 0.0;       ///< Hz, exponentially averaged over ~10 fixes
  uint64_t fixes = 0;
  double latency_p50 = 0.0, latency_p99 = 0.0;  ///< s
  bool no_motion = false, lost = false;
};

struct AnchorSnapshot {
  std::string id;
  int index = 0;
  Vec3 position = Vec3::Zero();
  int floor = -1;
  double last_seen = 0.0;  ///< unix time, 0 = never
  uint64_t measurements = 0;
  std::string sync;  ///< "ok" (heard within 5 s), "stale", "unknown" (never heard)
};

struct Alert {
  std::string kind;  ///< "no_motion" or "lost"
  std::string tag;
  double since = 0.0;  ///< site time the condition began
  double t = 0.0;      ///< site time of the evaluation
  Vec3 p = Vec3::Zero();
  int floor = -1;
  bool active = true;
  std::string message;
};
std::string alert_json(const Alert& alert, std::string_view site);

class LiveState {
 public:
  /// max_jump: the site clock follows a fix more than this far ahead of it only once a second tag
  /// confirms the new time (one tag's absurd time must not make every other tag "lost").
  LiveState(const Site& site, const AlertOptions& alerts, double max_jump = 300.0);

  /// Returns whether the fix is due for the history: at least `store_interval` s (of fix time)
  /// after the tag's last stored fix (0 = every fix).
  bool on_fix(const Fix& fix, int floor, double latency, double wall, double store_interval = 0.0);
  /// Every anchor named by the measurements was heard at `wall` (unix time).
  void on_measurements(const Epoch& epoch, double wall);
  /// Restores the latest fixes from the history after a restart: the newest `max_tags` at most,
  /// and only tags with valid ids (returns how many were skipped).
  size_t restore(const std::vector<StoredFix>& latest, size_t max_tags);
  /// Forgets the tag (the engine evicted it); an active alert of it ends with the next evaluation.
  void remove(const std::string& tag);
  /// Forgets every tag whose latest fix was published before `wall` (unix time): tags restored from
  /// the history that never report again are not known to the engine, which evicts the others.
  size_t remove_older_than(double wall);

  std::vector<TagSnapshot> tags() const;  ///< ordered by id
  size_t tag_count() const;
  std::optional<TagSnapshot> tag(const std::string& id) const;
  std::vector<AnchorSnapshot> anchors(double wall_now) const;
  /// Re-evaluates every tag; returns the alerts that started or ended since the last call.
  std::vector<Alert> evaluate_alerts();
  /// Tags the latest evaluate_alerts() looked at (the due ones): the measure of its cost.
  size_t last_evaluated() const { return last_evaluated_; }
  std::vector<Alert> active_alerts() const;
  double site_time() const { return site_time_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    Fix fix;
    int floor = -1;
    double last_seen = 0.0, rate = 0.0;
    uint64_t fixes = 0;
    Vec3 still_center = nan_vec3();
    double still_since = 0.0;
    double last_stored = -1e300;
    std::unique_ptr<LatencyHistogram> latency = std::make_unique<LatencyHistogram>();
    std::optional<Alert> no_motion, lost;
    double due = std::numeric_limits<double>::infinity();  ///< site time an alert may next start; the key in
                                                           ///< Stripe::due
  };
  using DueIndex = std::set<std::pair<double, Entry*>>;
  struct Stripe {
    mutable std::mutex mutex;
    std::unordered_map<std::string, Entry> tags;  // nodes are stable: Entry* stays valid
    DueIndex due;
    std::vector<Alert> changes;  // alerts ended by fixes or removals, published by the next evaluation
  };
  static constexpr size_t kStripes = 16;
  Stripe& stripe(const std::string& tag);
  const Stripe& stripe(const std::string& tag) const;
  static TagSnapshot snapshot(const Entry& e);
  void schedule(Stripe& s, Entry& e);
  void end_alert(Stripe& s, std::optional<Alert>& slot, const std::string& tag, double now,
                 std::string message);
  void evaluate(Stripe& s, Entry& e, const std::string& id, double now, std::vector<Alert>& changes);

  Site site_;
  AlertOptions options_;
  std::array<Stripe, kStripes> stripes_;
  std::atomic<double> site_time_{0.0};
  size_t last_evaluated_ = 0;
  double max_jump_;
  std::mutex clock_mutex_;  // the rare path: a fix far from the site clock
  std::string jump_tag_;
  double jump_t_ = 0.0;
  void advance_clock(const std::string& tag, double t);
  std::unique_ptr<std::atomic<double>[]> anchor_seen_;
  std::unique_ptr<std::atomic<uint64_t>[]> anchor_count_;
};

}  // namespace rtls::serve
