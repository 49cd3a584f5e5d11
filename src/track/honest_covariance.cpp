#include "rtls/track/honest_covariance.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace rtls::track {
namespace {

// M⁻¹ of a symmetric M whose eigenvalues are positive and within 10⁶ of each other, else zero.
template <class M>
M well_determined_inverse(const M& m) {
  Eigen::SelfAdjointEigenSolver<M> eig;
  eig.computeDirect(m);  // closed form for 2×2 and 3×3
  const auto& ev = eig.eigenvalues();
  if (eig.info() != Eigen::Success || !(ev.minCoeff() > 0.0) || ev.minCoeff() < 1e-6 * ev.maxCoeff())
    return M::Zero();
  return eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

void HonestCovariance::reset() {
  last_.fill({});
  sxy_.fill(0.0);
  sxx_.fill(0.0);
  syy_.fill(0.0);
  n_.fill(0.0);
  rho_.fill(0.0);
  nis_ = 1.0;
  floor_.setZero();
}

HonestCovariance::Last* HonestCovariance::slot(uint32_t key) {
  size_t i = (key * 2654435761u) % kSlots;
  for (size_t probe = 0; probe < kSlots; ++probe, i = (i + 1) % kSlots) {
    if (last_[i].key == key || last_[i].key == 0) return &last_[i];
  }
  return nullptr;  // full: this row is not paired
}

void HonestCovariance::learn(const HonestCovarianceOptions& o, const ObsList& rows,
                             std::span<const RowLinearisation> at, const TrackState& posterior, double t,
                             int judged_rows, double clamped_nis) {
  if (!o.enabled) return;
  if (judged_rows > 0) {
    const double a = 1.0 / std::max(1.0, o.nis_window);
    nis_ += a * (clamped_nis / judged_rows - nis_);
  }
  const int d = posterior.dims;
  // Pass 1: the rows' normalised residuals pair with the previous epoch's (ρ per kind).
  std::array<double, kMaxRows> z{};
  std::array<bool, kMaxRows> valid{};
  const int n = std::min(rows.n, static_cast<int>(at.size()));
  for (int i = 0; i < n; ++i) {
    const ScalarObs& obs = rows.rows[static_cast<size_t>(i)];
    const RowLinearisation& row = at[static_cast<size_t>(i)];
    if (!row.valid || !(row.r > 0.0) || !std::isfinite(row.nu)) continue;
    valid[static_cast<size_t>(i)] = true;
    const size_t k = obs.source.index();
    const double zi = std::clamp(row.nu / std::sqrt(row.r), -o.z_clamp, o.z_clamp);
    z[static_cast<size_t>(i)] = zi;
    const uint32_t key = row_identity(obs);
    Last* s = slot(key);
    if (s == nullptr) continue;
    if (s->key == key && t - s->t > 1e-9 && t - s->t <= o.max_dt) {
      // Exponentially forgetting sums, the memory growing from the prior's weight to `window`.
      n_[k] = std::min(n_[k] + 1.0, o.window);
      const double keep = 1.0 - 1.0 / o.window;
      sxy_[k] = keep * sxy_[k] + s->z * zi;
      sxx_[k] = keep * sxx_[k] + s->z * s->z;
      syy_[k] = keep * syy_[k] + zi * zi;
      const double prior = o.prior_rows * std::max(0.0, 1.0 - n_[k] / o.window);
      rho_[k] = std::clamp(sxy_[k] / std::sqrt((sxx_[k] + prior) * (syy_[k] + prior)), 0.0, o.max_rho);
    }
    *s = {key, t, zi};
  }
  // Pass 2: the persistent part of the rows mapped into the position through the epoch's weighted
  // least-squares gain G = M⁻¹ Hᵀ W (M = Hᵀ W H, W = 1/r): C_b = G Σ_b Gᵀ. Σ_b is built from groups that
  // share one persistent error: an anchor (its range bias enters every row it takes part in with the
  // row's coefficient, so TDOA rows sharing an anchor are correlated and a row repeated in the epoch
  // counts once), or a row identity for rows no anchor bias enters (angles, height). With one group per
  // row and one ρ this is (Σ hᵀh / (ρ r))⁻¹.
  Mat3 m = Mat3::Zero();
  groups_n_ = 0;
  for (int i = 0; i < n; ++i) {
    const ScalarObs& obs = rows.rows[static_cast<size_t>(i)];
    const size_t k = obs.source.index();
    if (!valid[static_cast<size_t>(i)] || rho_[k] < 0.01 || std::abs(z[static_cast<size_t>(i)]) > 3.5)
      continue;
    const RowLinearisation& row = at[static_cast<size_t>(i)];
    const Vec3 h(row.h(0), row.h(1), d == 3 ? row.h(2) : 0.0);
    const Vec3 hw = h / row.r;
    m += hw * h.transpose();
    const double persistent = rho_[k] * row.r;  // var of the row's persistent error
    double c2 = 0.0;
    for (size_t a = 0; a < obs.anchors.size(); ++a)
      if (obs.anchors[a] >= 0) c2 += obs.bias[a] * obs.bias[a];
    if (o.per_anchor && c2 > 0.0) {
      for (size_t a = 0; a < obs.anchors.size(); ++a) {
        if (obs.anchors[a] < 0 || obs.bias[a] == 0.0) continue;
        Group& g = group(kAnchorGroup | static_cast<uint64_t>(obs.anchors[a]));
        g.u += hw * obs.bias[a];
        g.s2 += persistent / c2;
        g.n += 1;
      }
    } else {
      Group& g = group(row_identity(obs));
      g.u += hw;
      g.s2 += persistent;
      g.n += 1;
    }
  }
  Mat3 spread = Mat3::Zero();
  for (int j = 0; j < groups_n_; ++j) {
    const Group& g = groups_[static_cast<size_t>(j)];
    spread += (g.s2 / g.n) * g.u * g.u.transpose();
  }
  floor_.setZero();
  // Only a well-determined map: with too few persistent rows the position is not constrained by them.
  // (Fixed-size closed-form solvers: no allocation.)
  if (d == 3) {
    const Mat3 mi = well_determined_inverse(m);
    floor_ = mi * spread * mi;
  } else {
    const Eigen::Matrix2d mi = well_determined_inverse(Eigen::Matrix2d(m.topLeftCorner<2, 2>()));
    floor_.topLeftCorner<2, 2>() = mi * spread.topLeftCorner<2, 2>() * mi;
  }
}

HonestCovariance::Group& HonestCovariance::group(uint64_t id) {
  for (int j = 0; j < groups_n_; ++j)
    if (groups_[static_cast<size_t>(j)].id == id) return groups_[static_cast<size_t>(j)];
  // Every row adds at most kMaxAnchorsPerMeasurement groups, so the array cannot overflow.
  Group& g = groups_[static_cast<size_t>(groups_n_++)];
  g = Group{id, Vec3::Zero(), 0.0, 0};
  return g;
}

Mat3 HonestCovariance::report(const HonestCovarianceOptions& o, const TrackState& posterior,
                              bool& high_residual) const {
  Mat3 c = posterior.position_cov();
  high_residual = false;
  if (!o.enabled) return c;
  c += floor_;
  high_residual = nis_ > o.flag_nis;
  return std::max(1.0, nis_) * c;
}

}  // namespace rtls::track
