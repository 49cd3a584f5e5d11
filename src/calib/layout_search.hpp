// Internal to calib: the consensus search of inter-anchor calibration (anchor_calibration.hpp).
//
// A least-squares fit finds the layout nearest its start. With blocked (NLOS) pairs the MDS start is
// bent by them, and an anchor can end up reflected through the plane of its partners: a local minimum
// that data snooping cannot leave, because there the good ranges look wrong. The search therefore fits
// from several starts, scores each layout by how many measured pairs agree with it, and keeps the best:
//   starts   the MDS of all pairs; the MDS without one pair, for the pairs that disagree most;
//            the best layout with one anchor reflected through the plane of its partners;
//   fit      robust (the options' loss), pairs whose mean residual exceeds the threshold left out,
//            then plain least squares on the rest;
//   score    Σ_p min(u_p², c²) over measured pairs p, u_p = mean residual / σ of the mean, c the
//            outlier threshold: a pair that disagrees costs the same however far off it is.
// Layouts that differ (after a rigid alignment) by more than the tolerance and score within the margin
// of the best are alternatives: the ranges cannot tell them apart.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "calib/calibration_problem.hpp"

namespace rtls::calib::detail {

/// The repeated measurements of one anchor pair.
struct PairEdges {
  int i = -1, j = -1;
  std::vector<int> edges;  ///< indices into the graph's edges
  double sigma = 0;        ///< m, σ of their inverse-variance weighted mean
};
std::vector<PairEdges> pairs_of(const RangeGraph& g);
/// Inverse-variance weighted mean residual (measured − modelled, m) of one pair's ranges.
double pair_residual(const Problem& p, const PairEdges& pair);

/// One fitted layout.
struct LayoutCandidate {
  std::vector<std::array<double, 3>> x;
  std::vector<double> b;
  std::vector<bool> outlier;  ///< per pair (pairs_of order)
  std::vector<double> u;      ///< per pair: mean residual / σ of the mean
  double score = 0;           ///< Σ min(u², c²)
  int start = 0;              ///< which start found it (0 = MDS of all pairs)
};

struct GaugeAnchors {
  int origin = 0, x_axis = 1, plane = 2;
};

struct LayoutSearch {
  std::vector<PairEdges> pairs;
  LayoutCandidate best;
  std::vector<LayoutCandidate> alternatives;  ///< distinct layouts within the margin of the best
  int starts = 0;                             ///< fits run
};

/// Runs the search on a problem whose graph, options and priors are set (proto.layout and proto.x are
/// filled by each start's gauge). Returns an error message (e.g. no start could be fitted) or "".
std::string search_layouts(const Problem& proto, const GaugeAnchors& gauge, GaugeKind& kind,
                           std::string& gauge_text, LayoutSearch& out);

/// Edge exclusions of the pairs marked in `pair_out` (never one that leaves an anchor with fewer than three
/// partners: those pairs are skipped, the largest |u| first keeps the worst ones out).
std::vector<bool> excluded_edges(const RangeGraph& g, const std::vector<PairEdges>& pairs,
                                 const std::vector<bool>& pair_out, const std::vector<double>& u);

/// Largest displacement between two layouts after a rigid alignment (reflection allowed) on the anchors
/// that agree, and the per-anchor displacement vectors (b − aligned a) in b's frame.
double layout_difference(const std::vector<std::array<double, 3>>& a,
                         const std::vector<std::array<double, 3>>& b, double tolerance,
                         std::vector<Vec3>* shifts = nullptr);

}  // namespace rtls::calib::detail
