// Inter-anchor ranges as a graph over anchor indices: what MDS and the least-squares calibration both
// start from. Ids are numbered in order of first appearance; repeated measurements of a pair stay
// separate edges (each is one residual), and pair_means() averages them for MDS.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/core/inter_anchor.hpp"

namespace rtls::calib {

struct RangeEdge {
  int i = -1, j = -1;  ///< anchor indices, i != j
  double range = 0;    ///< m
  double sigma = 0;    ///< m, > 0 (defaults applied)
  int source = -1;     ///< index into the input ranges
};

struct RangeGraph {
  std::vector<std::string> ids;
  std::vector<RangeEdge> edges;

  int size() const { return static_cast<int>(ids.size()); }
  std::optional<int> index(std::string_view id) const;
  /// n × n matrix of the (inverse-variance weighted) mean range per pair, NaN where no range exists.
  Eigen::MatrixXd pair_means(const std::vector<bool>& excluded = {}) const;
  /// Number of distinct partners of each anchor.
  std::vector<int> degrees(const std::vector<bool>& excluded = {}) const;
  /// True when every anchor is reachable from anchor 0 through measured pairs.
  bool connected(const std::vector<bool>& excluded = {}) const;
};

/// Builds the graph; sigma 0 becomes default_sigma. `order` lists ids that must come first (in that
/// order, e.g. the gauge anchors or the ids of an anchor file), the others follow by first appearance.
RangeGraph build_range_graph(std::span<const InterAnchorRange> ranges, double default_sigma,
                             std::span<const std::string> order = {});

}  // namespace rtls::calib
