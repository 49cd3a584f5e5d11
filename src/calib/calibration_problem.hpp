// Internal to calib: the least-squares problem of inter-anchor self-calibration (anchor_calibration.hpp)
// that the fit, the layout search and the report share: which coordinates are free, the Ceres solve,
// the whitened linearisation, and the gauge that turns a start layout into start values.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "rtls/calib/anchor_calibration.hpp"
#include "rtls/calib/range_graph.hpp"

namespace rtls::calib::detail {

// Which coordinates are held and at what value; which are free parameters (column index).
struct Layout {
  std::vector<std::array<bool, 3>> fixed;
  std::vector<std::array<int, 3>> col;
  std::vector<int> delay_col;
  int columns = 0;
};

struct Problem {
  const RangeGraph& g;
  const CalibrationOptions& o;
  std::vector<const AnchorPrior*> prior;  // per anchor, nullptr if none
  std::vector<std::array<double, 3>> x;
  std::vector<double> b;
  Layout layout;
};

inline Vec3 pos(const Problem& p, int i) {
  const auto& x = p.x[static_cast<size_t>(i)];
  return {x[0], x[1], x[2]};
}
/// Whether coordinate k (0 x, 1 y, 2 z) of the prior is given; a null prior gives none.
bool given(const AnchorPrior* a, int k);
double prior_value(const AnchorPrior& a, int k);

/// |a_i − a_j| of the current layout.
double edge_length(const Problem& p, int i, int j);
/// Measured − modelled range of one edge (delays included).
double edge_residual(const Problem& p, const RangeEdge& e);

/// One Ceres solve over the edges not excluded; robust = the options' loss, else plain least squares.
bool solve_once(Problem& p, const std::vector<bool>& excluded, bool robust);

// Whitened Jacobian of the used ranges (and soft priors) over the free parameters, and residuals.
struct Linearised {
  Eigen::MatrixXd j;
  Eigen::VectorXd r;
  std::vector<int> row_edge;  // edge index of each row, −1 for prior rows
};

/// ∂h/∂(free columns) of one range (unwhitened), with the two delays when they are estimated.
Eigen::RowVectorXd edge_row(const Problem& p, const RangeEdge& e, int columns);
Linearised linearise(const Problem& p, const std::vector<bool>& excluded);

/// Gauge and start values from a start layout (one row per anchor, any rigid frame, either handedness):
/// fills p.layout and p.x. Returns an error message or "".
std::string setup(Problem& p, const Eigen::MatrixX3d& start, int o, int ax, int pl, GaugeKind& kind,
                  std::string& gauge);
/// Puts the layout back on the side the gauge names (reflections are exact symmetries of ranges).
void unmirror(Problem& p, GaugeKind kind, int plane);

}  // namespace rtls::calib::detail
