#include "rtls/models/linear_system.hpp"

#include <cmath>

#include "rtls/models/aoa_model.hpp"
#include "rtls/models/range_model.hpp"
#include "rtls/models/tdoa_model.hpp"

namespace rtls::models {
namespace {

bool bad_index(const AnchorSet& a, int i) { return i < 0 || i >= a.size(); }
bool bad_sigma(double s) { return !std::isfinite(s) || s < 0.0; }
bool bad_weight(double w) { return !std::isfinite(w) || w <= 0.0; }

}  // namespace

const char* validate(const AnchorSet& anchors, const MeasurementView& m) {
  if (m.count() > kMaxMeasurements) return "more measurements in one epoch than kMaxMeasurements";
  for (const auto& r : m.ranges) {
    if (bad_index(anchors, r.anchor)) return "range refers to an unknown anchor";
    if (!std::isfinite(r.range)) return "range is not finite";
    if (bad_sigma(r.sigma) || bad_weight(r.weight)) return "range sigma/weight invalid";
  }
  for (const auto& d : m.tdoas) {
    if (bad_index(anchors, d.anchor_a) || bad_index(anchors, d.anchor_b))
      return "tdoa refers to an unknown anchor";
    if (d.anchor_a == d.anchor_b) return "tdoa pair uses the same anchor twice";
    if (!std::isfinite(d.ddiff)) return "tdoa difference is not finite";
    if (bad_sigma(d.sigma) || bad_weight(d.weight)) return "tdoa sigma/weight invalid";
  }
  for (const auto& a : m.aoas) {
    if (bad_index(anchors, a.sensor)) return "aoa refers to an unknown sensor";
    if (!std::isfinite(a.azimuth) || !std::isfinite(a.elevation)) return "aoa angle is not finite";
    if (a.elevation < 0.0 || a.elevation > kPi)
      return "aoa elevation outside [0, pi] (it is measured from +Z)";
    if (bad_sigma(a.sigma) || bad_weight(a.weight)) return "aoa sigma/weight invalid";
  }
  for (const auto& anchor : anchors.all())
    if (!anchor.position.allFinite()) return "anchor position is not finite";
  return nullptr;
}

void linearize(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p, LinearSystem& out) {
  const int n = m.rows();
  out.rows = n;
  out.jacobian.resize(n, 3);
  out.residual.resize(n);
  out.invalid_rows = 0;
  int row = 0;
  auto put = [&](const ScalarPrediction& pred, double z) {
    if (pred.valid) {
      out.jacobian.row(row) = pred.jacobian;
      out.residual(row) = z - pred.value;
    } else {
      out.jacobian.row(row).setZero();
      out.residual(row) = 0.0;
      ++out.invalid_rows;
    }
    ++row;
  };
  for (const auto& r : m.ranges) put(predict_range(p, anchors.position(r.anchor)), r.range);
  for (const auto& d : m.tdoas)
    put(predict_tdoa(p, anchors.position(d.anchor_a), anchors.position(d.anchor_b)), d.ddiff);
  for (const auto& a : m.aoas) {
    const AoaPrediction pred = predict_aoa(p, anchors.position(a.sensor));
    if (pred.valid) {
      out.jacobian.middleRows<2>(row) = pred.jacobian;
      out.residual(row) = wrap_angle(a.azimuth - pred.value(0));
      out.residual(row + 1) = a.elevation - pred.value(1);
    } else {
      out.jacobian.middleRows<2>(row).setZero();
      out.residual.segment<2>(row).setZero();
      out.invalid_rows += 2;
    }
    row += 2;
  }
}

double effective_sigma(double sigma, double default_sigma, double weight) {
  const double s = sigma > 0.0 ? sigma : default_sigma;
  return s / std::sqrt(weight);
}

void noise_covariance(const MeasurementView& m, const NoiseModel& noise, RowsSquare& q) {
  const int n = m.rows();
  q.setZero(n, n);
  int row = 0;
  for (const auto& r : m.ranges) {
    const double s = effective_sigma(r.sigma, noise.range_sigma, r.weight);
    q(row, row) = s * s;
    ++row;
  }
  const int tdoa0 = row;
  const int nt = static_cast<int>(m.tdoas.size());
  for (int i = 0; i < nt; ++i) {
    const double s = effective_sigma(m.tdoas[i].sigma, noise.tdoa_sigma, m.tdoas[i].weight);
    q(tdoa0 + i, tdoa0 + i) = s * s;
  }
  if (noise.tdoa_noise == TdoaNoise::kCorrelated && nt > 1) {
    // Per-anchor arrival variance: each difference splits its variance equally between its two anchors;
    // an anchor used by several differences takes the mean of their halves.
    auto arrival_var = [&](int anchor) {
      double sum = 0.0;
      int count = 0;
      for (int k = 0; k < nt; ++k) {
        const auto& d = m.tdoas[k];
        if (d.anchor_a == anchor || d.anchor_b == anchor) {
          sum += 0.5 * q(tdoa0 + k, tdoa0 + k);
          ++count;
        }
      }
      return sum / count;
    };
    for (int i = 0; i < nt; ++i) {
      const auto& di = m.tdoas[i];
      q(tdoa0 + i, tdoa0 + i) = arrival_var(di.anchor_a) + arrival_var(di.anchor_b);
    }
    for (int i = 0; i < nt; ++i) {
      const auto& di = m.tdoas[i];
      for (int j = i + 1; j < nt; ++j) {
        const auto& dj = m.tdoas[j];
        // D row of a difference: +1 at B, −1 at A.
        double c = 0.0;
        if (di.anchor_a == dj.anchor_a) c += arrival_var(di.anchor_a);
        if (di.anchor_b == dj.anchor_b) c += arrival_var(di.anchor_b);
        if (di.anchor_a == dj.anchor_b) c -= arrival_var(di.anchor_a);
        if (di.anchor_b == dj.anchor_a) c -= arrival_var(di.anchor_b);
        q(tdoa0 + i, tdoa0 + j) = c;
        q(tdoa0 + j, tdoa0 + i) = c;
      }
    }
  }
  row += nt;
  for (const auto& a : m.aoas) {
    const double s = effective_sigma(a.sigma, noise.aoa_sigma, a.weight);
    q(row, row) = s * s;
    q(row + 1, row + 1) = s * s;
    row += 2;
  }
}

bool Whitener::reset(const RowsSquare& q) {
  const int n = static_cast<int>(q.rows());
  diagonal_ = true;
  for (int i = 0; i < n && diagonal_; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j && q(i, j) != 0.0) {
        diagonal_ = false;
        break;
      }
  if (diagonal_) {
    inv_sigma_.resize(n);
    for (int i = 0; i < n; ++i) {
      if (!(q(i, i) > 0.0)) return false;
      inv_sigma_(i) = 1.0 / std::sqrt(q(i, i));
    }
    return true;
  }
  llt_.compute(q);
  return llt_.info() == Eigen::Success;
}

void Whitener::apply(RowsMat<3>& j, RowsVec& r) const {
  if (diagonal_) {
    j = inv_sigma_.asDiagonal() * j;
    r = r.cwiseProduct(inv_sigma_);
    return;
  }
  llt_.matrixL().solveInPlace(j);
  llt_.matrixL().solveInPlace(r);
}

void Whitener::apply(RowsVec& r) const {
  if (diagonal_) {
    r = r.cwiseProduct(inv_sigma_);
    return;
  }
  llt_.matrixL().solveInPlace(r);
}

}  // namespace rtls::models
