#include "rtls/ranging/antenna_delay.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace rtls::ranging {

AntennaDelayFit calibrate_antenna_delays(std::span<const DelayObservation> obs, int devices,
                                         const DelayFitOptions& o) {
  AntennaDelayFit fit;
  fit.observations = static_cast<int>(obs.size());
  if (devices <= 0) return fit;
  fit.delay.assign(static_cast<size_t>(devices), 0.0);
  fit.sigma.assign(static_cast<size_t>(devices), 0.0);
  fit.covariance = Eigen::MatrixXd::Zero(devices, devices);

  // Free delays get consecutive columns; fixed ones are moved to the right-hand side.
  std::vector<int> column(static_cast<size_t>(devices), 0);
  for (const auto& [index, value] : o.fixed) {
    if (index < 0 || index >= devices || !std::isfinite(value)) return fit;
    column[static_cast<size_t>(index)] = -1;
    fit.delay[static_cast<size_t>(index)] = value;
  }
  int free = 0;
  for (int& c : column)
    if (c == 0) c = free++;
  for (const auto& ob : obs)
    if (ob.device_i < 0 || ob.device_i >= devices || ob.device_j < 0 || ob.device_j >= devices ||
        ob.device_i == ob.device_j || !std::isfinite(ob.measured_range) || !std::isfinite(ob.true_distance))
      return fit;
  fit.dof = fit.observations - free;
  if (fit.observations < free || free == 0) {
    fit.status = free == 0 ? DelayFitStatus::kOk : DelayFitStatus::kTooFewObservations;
    return fit;
  }

  const double c = o.speed_of_light;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(fit.observations, free);
  Eigen::VectorXd y(fit.observations);
  for (int k = 0; k < fit.observations; ++k) {
    const auto& ob = obs[static_cast<size_t>(k)];
    y(k) = ob.measured_range - ob.true_distance;
    for (const int dev : {ob.device_i, ob.device_j}) {
      const int col = column[static_cast<size_t>(dev)];
      if (col < 0)
        y(k) -= c * fit.delay[static_cast<size_t>(dev)];
      else
        a(k, col) += c;
    }
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < free) {
    fit.status = DelayFitStatus::kUnobservable;
    return fit;
  }
  const Eigen::VectorXd x = qr.solve(y);
  const Eigen::VectorXd r = y - a * x;
  fit.residual_rms = std::sqrt(r.squaredNorm() / fit.observations);
  if (o.range_sigma > 0.0)
    fit.range_sigma = o.range_sigma;
  else
    fit.range_sigma =
        fit.dof > 0 ? std::sqrt(r.squaredNorm() / fit.dof) : std::numeric_limits<double>::quiet_NaN();
  const Eigen::MatrixXd cov_free = fit.range_sigma * fit.range_sigma * (a.transpose() * a).inverse();
  for (int i = 0; i < devices; ++i) {
    const int ci = column[static_cast<size_t>(i)];
    if (ci < 0) continue;
    fit.delay[static_cast<size_t>(i)] = x(ci);
    for (int j = 0; j < devices; ++j) {
      const int cj = column[static_cast<size_t>(j)];
      if (cj >= 0) fit.covariance(i, j) = cov_free(ci, cj);
    }
    fit.sigma[static_cast<size_t>(i)] = std::sqrt(fit.covariance(i, i));
  }
  fit.status = DelayFitStatus::kOk;
  return fit;
}

PairBias pair_bias(std::span<const double> ranges, double true_distance) {
  PairBias b;
  b.n = static_cast<int>(ranges.size());
  if (b.n == 0) return b;
  double sum = 0.0;
  for (const double r : ranges) sum += r - true_distance;
  b.bias = sum / b.n;
  if (b.n > 1) {
    double ss = 0.0;
    for (const double r : ranges) ss += (r - true_distance - b.bias) * (r - true_distance - b.bias);
    b.standard_error = std::sqrt(ss / (b.n - 1) / b.n);
  }
  return b;
}

std::string_view delay_fit_status_name(DelayFitStatus status) {
  switch (status) {
    case DelayFitStatus::kOk:
      return "ok";
    case DelayFitStatus::kTooFewObservations:
      return "too few observations";
    case DelayFitStatus::kUnobservable:
      return "unobservable";
    case DelayFitStatus::kInvalidInput:
      return "invalid input";
  }
  return "?";
}

}  // namespace rtls::ranging
