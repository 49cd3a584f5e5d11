// Anchor self-calibration from inter-anchor ranges (N anchors, general): MDS start, robust nonlinear
// least squares on Ceres, a gauge fix, per-anchor covariance, detection of inconsistent ranges and,
// where the range set allows, the antenna delays. docs/calibration.md gives the equations.
//
// Model of one range between anchors i and j:  r = |a_i − a_j| + b_i + b_j + e,  e ~ N(0, σ²),
// with b the per-anchor range offset (antenna delay expressed in metres; 0 unless estimate_delays).
//
// Gauge (ranges fix the shape only; the frame is chosen):
//   * known points: ≥ 3 anchors with x, y and z all given (priors) → the priors are the frame;
//   * otherwise origin = (0, 0, ·), x_axis on +X (y = 0), plane in the XY half-plane y > 0, and
//       - no height priors: origin, x_axis and plane have z = 0 and the remaining anchors are put on
//         the side with Σ z ≥ 0 (ranges cannot tell a configuration from its mirror image);
//       - height priors on ≥ 3 anchors: z comes from them (x_axis and plane keep a free z).
// Priors with sigma 0 hold their coordinates fixed; sigma > 0 adds them as measurements.
//
// Start: a consensus search (search = true) fits from several starts — the MDS of all pairs, the MDS
// without one pair, the best layout with one anchor reflected through its partners' plane — and keeps
// the layout most measured pairs agree with; its disagreeing pairs start out excluded. Layouts that
// differ but fit as well are reported as alternatives (ambiguous = true): missing pairs can leave an
// anchor free to flip, and then no σ of one layout describes the error.
//
// Inconsistent ranges (NLOS, a wrong id) are then found by data snooping: after a robust (Cauchy) pass,
// the plain least-squares fit is repeated while the largest standardised residual
// w = e / (σ·√r) (r = redundancy number, the diagonal of I − H) exceeds outlier_threshold; that range
// is flagged and left out. Ranges with r ≈ 0 cannot be checked and are marked so.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/inter_anchor.hpp"
#include "rtls/core/types.hpp"
#include "rtls/models/robust_loss.hpp"

namespace rtls::calib {

struct AnchorPrior {
  std::string id;
  double x = kNaN, y = kNaN, z = kNaN;  ///< m; NaN = not known
  double sigma = 0;                     ///< m, 1σ of each given coordinate; 0 = exact (held fixed)
};

struct CalibrationOptions {
  std::string origin, x_axis, plane;  ///< gauge anchor ids; empty = the first three anchors of the input
  std::vector<AnchorPrior> priors;
  bool estimate_delays = false;
  double default_sigma = 0.05;     ///< m, for ranges without sigma
  Loss loss = Loss::kCauchy;       ///< loss of the robust pass (models/robust_loss.hpp)
  double loss_scale = 3.0;         ///< its threshold, in σ
  double outlier_threshold = 3.5;  ///< |w| above which a range is flagged
  int max_rejections = -1;         ///< -1: at most half the redundancy
  double min_redundancy = 0.05;    ///< ranges with r below this cannot be tested
  /// Flag only ranges that read long (w > threshold): NLOS and multipath only ever add path length,
  /// while the negative residuals that an NLOS range smears into its neighbours are then not mistaken
  /// for outliers. Off: |w| is tested (typing errors, wrong ids).
  bool one_sided = false;
  int max_iterations = 200;
  bool search = true;             ///< consensus search over starts; off: one robust fit from the MDS start
  int search_starts = 32;         ///< MDS starts without one pair (the most disagreeing pairs first)
  double ambiguity_margin = 9.0;  ///< another layout scoring within this of the best is as good
  double ambiguity_tolerance = 0.10;  ///< m, layouts closer than this after a rigid alignment are one
};

struct CalibratedAnchor {
  std::string id;
  Vec3 position = nan_vec3();  ///< m, in the gauge frame
  Mat3 cov = nan_mat3();       ///< m², from the range σ (not rescaled); 0 for coordinates held fixed
  double delay = 0;            ///< m, range offset b (0 when not estimated)
  double delay_sigma = 0;      ///< m
  Vec3 sigma() const { return cov.diagonal().cwiseMax(0.0).cwiseSqrt(); }
};

struct RangeCheck {
  int source = -1;             ///< index into the input ranges
  double residual = kNaN;      ///< m, measured − modelled
  double standardised = kNaN;  ///< w; NaN when untestable
  double redundancy = kNaN;    ///< r in [0, 1]
  bool flagged = false;        ///< inconsistent with the others, left out of the solution
};

/// The frame the anchors are expressed in, i.e. what removes the free translation, rotation and
/// mirror of range-only data.
enum class GaugeKind : uint8_t {
  kFree,          ///< origin, +X through one anchor, XY plane through a third, the others on z >= 0
  kKnownHeights,  ///< origin and +X as kFree, the vertical from three or more anchors of known height
  kKnownPoints,   ///< fitted to three or more anchors with x, y and z known (handedness fixed too)
};

/// A layout that fits the ranges as well as the solution but differs from it.
struct AlternativeLayout {
  std::vector<CalibratedAnchor> anchors;  ///< positions in the gauge frame (no covariance)
  std::vector<std::string> moved;         ///< anchors farther than ambiguity_tolerance from the solution
  double max_shift = 0;                   ///< m, largest anchor displacement after a rigid alignment
  double score_difference = 0;            ///< its consensus score minus the solution's (>= 0)
  std::vector<int> flagged;               ///< input ranges that disagree with it
};

struct CalibrationResult {
  bool ok = false;
  std::string message;  ///< why it failed (names the anchor or the missing condition)
  std::vector<CalibratedAnchor> anchors;
  std::vector<RangeCheck> ranges;  ///< one per input range, in input order
  double rms_residual = kNaN;      ///< m, over the ranges used
  double chi2 = kNaN;              ///< Σ w² of the used ranges and soft priors
  int dof = 0;                     ///< used rows − free parameters
  int flagged = 0;
  GaugeKind gauge_kind = GaugeKind::kFree;
  std::string gauge;  ///< which frame was used, in words (gauge_kind with the anchors it names)
  /// Other layouts fit as well (see alternatives); the covariance of each anchor that moves between them
  /// includes the move (cov += d dᵀ), so its σ covers either answer.
  bool ambiguous = false;
  std::vector<AlternativeLayout> alternatives;
  int starts = 0;  ///< fits run by the consensus search (1 without it)

  /// The anchors as a set (antenna_delay = b / c in seconds).
  AnchorSet anchor_set() const;
  /// The anchor with this id, nullptr if none.
  const CalibratedAnchor* find(std::string_view id) const;
};

CalibrationResult calibrate_anchors(std::span<const InterAnchorRange> ranges,
                                    const CalibrationOptions& options);

/// Expresses true positions in the free gauge of calibrate_anchors (origin at o, x_axis on +X, plane in
/// the XY half-plane y > 0, Σ z ≥ 0): the frame in which simulated truth is compared with the result.
std::vector<Vec3> to_free_gauge(std::span<const Vec3> positions, int origin, int x_axis, int plane);

}  // namespace rtls::calib
