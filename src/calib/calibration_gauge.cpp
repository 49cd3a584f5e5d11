// The gauge of inter-anchor calibration (anchor_calibration.hpp): which frame the layout is given in.
#include <fmt/format.h>

#include <Eigen/Dense>

#include "calib/calibration_problem.hpp"
#include "calib/gauge_frame.hpp"

namespace rtls::calib::detail {
namespace {

// No anchor position known: the gauge is fixed by three anchors (origin, +X, the XY plane).
std::string free_gauge(Problem& p, Eigen::MatrixX3d& x, int o, int ax, int pl, GaugeKind& kind,
                       std::string& gauge) {
  const Vec3 xo = x.row(o).transpose();
  const Vec3 up = (Vec3(x.row(ax).transpose()) - xo).cross(Vec3(x.row(pl).transpose()) - xo);
  if (up.norm() < 1e-9) return "the gauge anchors (origin, x-axis, plane) are collinear";
  to_frame(x, up.normalized(), 0.0, o, ax, pl);
  if (x.col(2).sum() < 0) x.col(2) *= -1.0;
  p.layout.fixed[static_cast<size_t>(o)] = {true, true, true};
  p.layout.fixed[static_cast<size_t>(ax)][1] = p.layout.fixed[static_cast<size_t>(ax)][2] = true;
  p.layout.fixed[static_cast<size_t>(pl)][2] = true;
  kind = GaugeKind::kFree;
  gauge = fmt::format("origin '{}', +X through '{}', XY plane through '{}' (y > 0), others on z >= 0",
                      p.g.ids[static_cast<size_t>(o)], p.g.ids[static_cast<size_t>(ax)],
                      p.g.ids[static_cast<size_t>(pl)]);
  return "";
}

// Anchors of known height give the vertical; x and y stay free up to the origin and the +X direction.
std::string height_gauge(Problem& p, Eigen::MatrixX3d& x, const std::vector<int>& height_idx, int o, int ax,
                         int pl, GaugeKind& kind, std::string& gauge) {
  if (height_idx.size() < 3)
    return fmt::format("known heights need at least three anchors (got {})", height_idx.size());
  // Fit h_i = nᵀ x_i + c over the anchors of known height: n is the up direction of the MDS frame.
  Eigen::MatrixXd a(static_cast<Eigen::Index>(height_idx.size()), 4);
  Eigen::VectorXd h(a.rows());
  for (size_t k = 0; k < height_idx.size(); ++k) {
    a.row(static_cast<Eigen::Index>(k)) << x.row(height_idx[k]), 1.0;
    h(static_cast<Eigen::Index>(k)) = p.prior[static_cast<size_t>(height_idx[k])]->z;
  }
  const Eigen::Vector4d nc = a.colPivHouseholderQr().solve(h);
  const Vec3 nvec = nc.head<3>();
  if (!(nvec.norm() > 1e-6))
    return "the anchors of known height do not fix the vertical (their heights are all equal and they "
           "are collinear, or too few)";
  const double z_o = nvec.normalized().dot(Vec3(x.row(o).transpose())) + nc(3) / nvec.norm();
  to_frame(x, nvec.normalized(), z_o, o, ax, pl);
  p.layout.fixed[static_cast<size_t>(o)][0] = p.layout.fixed[static_cast<size_t>(o)][1] = true;
  p.layout.fixed[static_cast<size_t>(ax)][1] = true;
  kind = GaugeKind::kKnownHeights;
  gauge = fmt::format("origin '{}' at x = y = 0, +X through '{}', '{}' at y > 0, heights from {} anchors",
                      p.g.ids[static_cast<size_t>(o)], p.g.ids[static_cast<size_t>(ax)],
                      p.g.ids[static_cast<size_t>(pl)], height_idx.size());
  return "";
}

// Start values (the aligned MDS, fixed coordinates at their prior) and the column of every free unknown.
void start_and_columns(Problem& p, const Eigen::MatrixX3d& x) {
  const int n = p.g.size();
  p.x.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) p.x[static_cast<size_t>(i)][static_cast<size_t>(k)] = x(i, k);
    const AnchorPrior* a = p.prior[static_cast<size_t>(i)];
    for (int k = 0; k < 3; ++k)
      if (given(a, k) && p.layout.fixed[static_cast<size_t>(i)][static_cast<size_t>(k)])
        p.x[static_cast<size_t>(i)][static_cast<size_t>(k)] = prior_value(*a, k);
  }
  p.b.assign(static_cast<size_t>(n), 0.0);
  p.layout.col.assign(static_cast<size_t>(n), {-1, -1, -1});
  p.layout.delay_col.assign(static_cast<size_t>(n), -1);
  int c = 0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      if (!p.layout.fixed[static_cast<size_t>(i)][static_cast<size_t>(k)])
        p.layout.col[static_cast<size_t>(i)][static_cast<size_t>(k)] = c++;
  if (p.o.estimate_delays)
    for (int i = 0; i < n; ++i) p.layout.delay_col[static_cast<size_t>(i)] = c++;
  p.layout.columns = c;
}

}  // namespace

std::string setup(Problem& p, const Eigen::MatrixX3d& mds, int o, int ax, int pl, GaugeKind& kind,
                  std::string& gauge) {
  const int n = p.g.size();
  Eigen::MatrixX3d x = mds;
  p.layout.fixed.assign(static_cast<size_t>(n), {false, false, false});
  std::vector<int> full_idx, height_idx;
  std::vector<Vec3> full_dst;
  for (int i = 0; i < n; ++i) {
    const AnchorPrior* a = p.prior[static_cast<size_t>(i)];
    if (given(a, 0) && given(a, 1) && given(a, 2)) {
      full_idx.push_back(i);
      full_dst.emplace_back(a->x, a->y, a->z);
    }
    if (given(a, 2)) height_idx.push_back(i);
    for (int k = 0; k < 3; ++k)
      if (given(a, k) && a->sigma <= 0) p.layout.fixed[static_cast<size_t>(i)][static_cast<size_t>(k)] = true;
  }
  if (full_idx.size() >= 3) {
    align_to_points(x, full_idx, full_dst);
    kind = GaugeKind::kKnownPoints;
    gauge = fmt::format("known points ({} anchors with x, y, z given)", full_idx.size());
  } else {
    for (int i = 0; i < n; ++i)
      if ((given(p.prior[static_cast<size_t>(i)], 0) || given(p.prior[static_cast<size_t>(i)], 1)))
        return fmt::format("anchor '{}': known x or y needs at least three anchors with x, y and z known",
                           p.g.ids[static_cast<size_t>(i)]);
    const std::string err = height_idx.empty() ? free_gauge(p, x, o, ax, pl, kind, gauge)
                                               : height_gauge(p, x, height_idx, o, ax, pl, kind, gauge);
    if (!err.empty()) return err;
  }
  start_and_columns(p, x);
  return "";
}

// Known points already fix the handedness.
void unmirror(Problem& p, GaugeKind kind, int plane) {
  if (kind == GaugeKind::kKnownPoints) return;
  if (p.x[static_cast<size_t>(plane)][1] < 0)
    for (auto& xi : p.x) xi[1] = -xi[1];
  double zsum = 0;
  for (const auto& xi : p.x) zsum += xi[2];
  if (kind == GaugeKind::kFree && zsum < 0)
    for (auto& xi : p.x) xi[2] = -xi[2];
}

}  // namespace rtls::calib::detail
