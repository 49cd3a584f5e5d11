#include "rtls/calib/range_graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rtls::calib {

std::optional<int> RangeGraph::index(std::string_view id) const {
  const auto it = std::find(ids.begin(), ids.end(), id);
  if (it == ids.end()) return std::nullopt;
  return static_cast<int>(it - ids.begin());
}

namespace {
bool is_excluded(const std::vector<bool>& excluded, size_t k) { return k < excluded.size() && excluded[k]; }
}  // namespace

Eigen::MatrixXd RangeGraph::pair_means(const std::vector<bool>& excluded) const {
  const int n = size();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(n, n), wsum = Eigen::MatrixXd::Zero(n, n);
  for (size_t k = 0; k < edges.size(); ++k) {
    if (is_excluded(excluded, k)) continue;
    const RangeEdge& e = edges[k];
    const double w = 1.0 / (e.sigma * e.sigma);
    sum(e.i, e.j) += w * e.range;
    wsum(e.i, e.j) += w;
    sum(e.j, e.i) += w * e.range;
    wsum(e.j, e.i) += w;
  }
  Eigen::MatrixXd d(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      d(i, j) =
          i == j ? 0.0 : (wsum(i, j) > 0 ? sum(i, j) / wsum(i, j) : std::numeric_limits<double>::quiet_NaN());
  return d;
}

std::vector<int> RangeGraph::degrees(const std::vector<bool>& excluded) const {
  const Eigen::MatrixXd d = pair_means(excluded);
  std::vector<int> out(ids.size(), 0);
  for (int i = 0; i < size(); ++i)
    for (int j = 0; j < size(); ++j)
      if (i != j && std::isfinite(d(i, j))) ++out[static_cast<size_t>(i)];
  return out;
}

bool RangeGraph::connected(const std::vector<bool>& excluded) const {
  if (ids.empty()) return false;
  const Eigen::MatrixXd d = pair_means(excluded);
  std::vector<bool> seen(ids.size(), false);
  std::vector<int> stack{0};
  seen[0] = true;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int j = 0; j < size(); ++j)
      if (!seen[static_cast<size_t>(j)] && std::isfinite(d(i, j))) {
        seen[static_cast<size_t>(j)] = true;
        stack.push_back(j);
      }
  }
  return std::all_of(seen.begin(), seen.end(), [](bool b) { return b; });
}

RangeGraph build_range_graph(std::span<const InterAnchorRange> ranges, double default_sigma,
                             std::span<const std::string> order) {
  RangeGraph g;
  auto id_index = [&g](const std::string& id) {
    if (auto k = g.index(id)) return *k;
    g.ids.push_back(id);
    return g.size() - 1;
  };
  for (const std::string& id : order) id_index(id);
  for (size_t k = 0; k < ranges.size(); ++k) {
    const InterAnchorRange& r = ranges[k];
    RangeEdge e;
    e.i = id_index(r.a);
    e.j = id_index(r.b);
    e.range = r.range;
    e.sigma = r.sigma > 0 ? r.sigma : default_sigma;
    e.source = static_cast<int>(k);
    g.edges.push_back(e);
  }
  return g;
}

}  // namespace rtls::calib
