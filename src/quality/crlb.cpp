#include "rtls/quality/crlb.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace rtls::quality {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Inverts the symmetric dims × dims information block through its eigen-decomposition (the condition
/// number comes for free, and a singular F is caught before anything is divided by ~0).
template <int N>
void invert_block(const Eigen::Matrix<double, N, N>& f, Crlb& out) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(f);
  const auto& ev = eig.eigenvalues();  // ascending
  const double lmin = ev(0);
  const double lmax = ev(N - 1);
  out.condition = lmin > 0.0 ? lmax / lmin : kInf;
  out.weak_direction.setZero();
  out.weak_direction.template head<N>() = eig.eigenvectors().col(0);
  if (!(lmax > 0.0) || !(lmin > lmax / kMaxFisherCondition)) {
    out.status = CrlbStatus::kDegenerate;
    out.message = "degenerate geometry: a direction is unobservable (see weak_direction)";
    out.cov = nan_mat3();
    out.rms = kInf;
    out.sigma = Vec3::Constant(kInf);
    if constexpr (N == 2) out.sigma.z() = 0.0;
    return;
  }
  out.cov.setZero();
  out.cov.template topLeftCorner<N, N>() =
      eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  out.sigma = out.cov.diagonal().cwiseSqrt();
  out.rms = std::sqrt(out.cov.trace());
  out.status = CrlbStatus::kOk;
}

}  // namespace

Crlb crlb_from_fisher(const Mat3& information, int dims) {
  Crlb out;
  out.dims = dims;
  out.information = information;
  if (dims != 2 && dims != 3) {
    out.message = "dims must be 2 or 3";
    return out;
  }
  const auto block_finite =
      dims == 2 ? information.topLeftCorner<2, 2>().allFinite() : information.allFinite();
  if (!block_finite) {
    out.message = "information matrix is not finite";
    return out;
  }
  if (dims == 2) {
    out.information.row(2).setZero();
    out.information.col(2).setZero();
    invert_block<2>(out.information.topLeftCorner<2, 2>(), out);
  } else {
    invert_block<3>(out.information, out);
  }
  return out;
}

Crlb crlb(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p, const NoiseModel& noise,
          int dims) {
  const Fisher f = fisher_information(anchors, m, p, noise, dims);
  Crlb out;
  if (f.status != CrlbStatus::kOk) {
    out.dims = dims;
    out.status = f.status;
    out.message = f.message;
    return out;
  }
  out = crlb_from_fisher(f.information, dims);
  out.rows = f.rows;
  out.redundant_tdoa = f.redundant_tdoa;
  return out;
}

}  // namespace rtls::quality
