// Multidimensional scaling: an anchor configuration (up to a rigid motion and a reflection) from a
// distance matrix. Classical MDS (Torgerson) needs every distance; missing ones are first filled with
// shortest-path distances through the measured pairs, and SMACOF (weighted stress majorisation,
// weights 1/σ² on measured pairs, 0 on missing ones) then fits the measured distances only. The
// result is only a start for the least-squares calibration (anchor_calibration.hpp).
#pragma once

#include <Eigen/Core>
#include <string>

#include "rtls/calib/range_graph.hpp"

namespace rtls::calib {

struct MdsResult {
  bool ok = false;
  std::string message;  ///< why it failed
  Eigen::MatrixX3d x;   ///< n × 3 configuration, centred
  double stress = 0;    ///< Σ w (|x_i − x_j| − d_ij)² over measured pairs, after SMACOF
  int iterations = 0;   ///< SMACOF iterations run
};

/// Classical MDS of a complete symmetric distance matrix (zero diagonal): B = −½ J D⊙D J,
/// x = V₃ Λ₃^½ (negative eigenvalues clamped to 0).
MdsResult classical_mds(const Eigen::MatrixXd& d);

/// Guttman-transform iterations X ← V⁺ B(X) X on the weighted stress; w(i, j) = 0 marks a missing pair.
MdsResult smacof(const Eigen::MatrixXd& d, const Eigen::MatrixXd& w, const Eigen::MatrixX3d& start,
                 int max_iterations = 300, double tolerance = 1e-10);

/// Shortest-path completion + classical MDS + SMACOF on the measured pairs (excluded edges ignored).
MdsResult mds_initialise(const RangeGraph& graph, const std::vector<bool>& excluded = {});

}  // namespace rtls::calib
