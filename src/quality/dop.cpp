#include "rtls/quality/dop.hpp"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <limits>

#include "rtls/models/linear_system.hpp"
#include "rtls/models/range_model.hpp"

namespace rtls::quality {
namespace {

constexpr double kNoDop = std::numeric_limits<double>::infinity();

Dop degenerate_dop(bool has_clock) {
  Dop d;
  d.status = CrlbStatus::kDegenerate;
  d.gdop = d.pdop = d.hdop = d.vdop = kNoDop;
  d.tdop = has_clock ? kNoDop : kNaN;
  return d;
}

/// (HᵀH)⁻¹ of the pseudorange model for N = dims + 1 unknowns (position block, then the offset b).
template <int N>
Dop pseudorange_block(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p) {
  using Mat = Eigen::Matrix<double, N, N>;
  Mat hth = Mat::Zero();
  for (const auto& r : m.ranges) {
    const models::ScalarPrediction pred = models::predict_range(p, anchors.position(r.anchor));
    if (!pred.valid) continue;
    Eigen::Matrix<double, N, 1> h;
    h.template head<N - 1>() = pred.jacobian.transpose().template head<N - 1>();
    h(N - 1) = 1.0;
    hth += h * h.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Mat> eig(hth);
  const auto& ev = eig.eigenvalues();
  if (!(ev(N - 1) > 0.0) || !(ev(0) > ev(N - 1) / kMaxFisherCondition)) return degenerate_dop(true);
  const Mat inv = eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  Dop d;
  d.status = CrlbStatus::kOk;
  d.hdop = std::sqrt(inv(0, 0) + inv(1, 1));
  d.vdop = N == 4 ? std::sqrt(inv(2, 2)) : 0.0;
  d.pdop = std::sqrt(inv.diagonal().template head<N - 1>().sum());
  d.tdop = std::sqrt(inv(N - 1, N - 1));
  d.gdop = std::sqrt(inv.trace());
  return d;
}

}  // namespace

Dop dop_from_crlb(const Crlb& unit_bound) {
  if (unit_bound.status == CrlbStatus::kDegenerate) return degenerate_dop(false);
  Dop d;
  d.status = unit_bound.status;
  if (!unit_bound.ok()) return d;
  const Mat3& c = unit_bound.cov;
  d.pdop = unit_bound.rms;
  d.hdop = std::sqrt(c(0, 0) + c(1, 1));
  d.vdop = std::sqrt(c(2, 2));  // 0 in 2D (z fixed)
  d.gdop = d.pdop;              // no clock term is estimated
  return d;
}

Dop dop(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p, int dims, const DopUnits& units) {
  if (m.count() > kMaxMeasurements || !(units.angle_sigma > 0.0)) return {};
  // Every measurement at its kind's unit noise (NoiseModel::unit), on the stack.
  MeasurementArrays unit(m);
  for_each_kind(unit, [](auto& list) {
    for (size_t i = 0; i < list.size(); ++i) {
      list[i].sigma = 0.0;
      list[i].weight = 1.0;
    }
  });
  NoiseModel noise = NoiseModel::unit(units.angle_sigma);
  noise.tdoa_noise = units.tdoa_noise;
  return dop_from_crlb(crlb(anchors, unit.view(), p, noise, dims));
}

Dop pseudorange_dop(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p, int dims) {
  const MeasurementView ranges_only{m.ranges, {}, {}};
  if (models::validate(anchors, ranges_only) != nullptr || !p.allFinite()) return {};
  if (dims == 3) return pseudorange_block<4>(anchors, ranges_only, p);
  if (dims == 2) return pseudorange_block<3>(anchors, ranges_only, p);
  return {};
}

}  // namespace rtls::quality
