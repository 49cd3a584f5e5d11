#include "rtls/models/linear_system.hpp"

#include <cmath>
#include <string>

#include "rtls/models/kinds.hpp"

namespace rtls::models {
namespace {

bool bad_sigma(double s) { return !std::isfinite(s) || s < 0.0; }
bool bad_weight(double w) { return !std::isfinite(w) || w <= 0.0; }

// "range sigma/weight invalid": built once per kind from its name (a static message, as validate returns).
template <class K>
const char* invalid_sigma_message() {
  static const std::string text = std::string(K::kName) + " sigma/weight invalid";
  return text.c_str();
}

}  // namespace

const char* validate(const AnchorSet& anchors, const MeasurementView& m) {
  if (m.count() > kMaxMeasurements) return "more measurements in one epoch than kMaxMeasurements";
  const char* error = nullptr;
  for_each_kind(m, [&](const auto& list) {
    using K = KindOf<decltype(list)>;
    for (const K& x : list) {
      if (error != nullptr) return;
      for (int a : Model<K>::anchors(x))
        if (a < 0 || a >= anchors.size()) error = Model<K>::kUnknownAnchor;
      if (error == nullptr) error = Model<K>::check(x);
      if (error == nullptr && (bad_sigma(x.sigma) || bad_weight(x.weight)))
        error = invalid_sigma_message<K>();
    }
  });
  if (error != nullptr) return error;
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
  for_each_kind(m, [&](const auto& list) {
    using K = KindOf<decltype(list)>;
    constexpr int kRows = Model<K>::kRows;
    for (const K& x : list) {
      const auto pred = predict(x, anchors, p);
      if (pred.valid) {
        out.jacobian.template middleRows<kRows>(row) = pred.tag;
        out.residual.template segment<kRows>(row) = residual(x, pred.value);
      } else {
        out.jacobian.template middleRows<kRows>(row).setZero();
        out.residual.template segment<kRows>(row).setZero();
        out.invalid_rows += kRows;
      }
      row += kRows;
    }
  });
}

void anchor_jacobian(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p,
                     Eigen::MatrixXd& out) {
  out.setZero(m.rows(), 3 * anchors.size());
  int row = 0;
  for_each_kind(m, [&](const auto& list) {
    using K = KindOf<decltype(list)>;
    constexpr int kRows = Model<K>::kRows;
    for (const K& x : list) {
      const auto pred = predict(x, anchors, p);
      const auto idx = Model<K>::anchors(x);
      if (pred.valid)
        for (size_t k = 0; k < idx.size(); ++k) out.block<kRows, 3>(row, 3 * idx[k]) += pred.anchor[k];
      row += kRows;
    }
  });
}

void noise_covariance(const MeasurementView& m, const NoiseModel& noise, RowsSquare& q) {
  const int n = m.rows();
  q.setZero(n, n);
  int row = 0;
  for_each_kind(m, [&](const auto& list) {
    using K = KindOf<decltype(list)>;
    const int first = row;
    for (const K& x : list) {
      const double s = sigma_of(x, noise);
      for (int k = 0; k < Model<K>::kRows; ++k, ++row) q(row, row) = s * s;
    }
    // Kinds whose rows share noise (TDOAs through their anchors) fill their off-diagonal block.
    if constexpr (requires { Model<K>::correlate(list, first, noise, q); })
      Model<K>::correlate(list, first, noise, q);
  });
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
