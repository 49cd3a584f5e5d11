// A measurement of any registered kind as a Ceres cost, from its model's analytic Jacobians
// (models/kinds.hpp): calibration differentiates the same h(p, a) the solvers and trackers use instead
// of re-deriving it. Parameter blocks: the tag position p (3), each anchor the kind involves (3 each),
// then, with offsets, one range offset per anchor (1 each, entering as the model's range_bias):
//   r = (h(p, a) + Σ_k c_k o_k − z) / σ   (angle rows wrapped)
// Private to calib.
#pragma once

#include <ceres/cost_function.h>

#include "rtls/models/kinds.hpp"

namespace rtls::calib {

template <class K>
class MeasurementCost final : public ceres::CostFunction {
 public:
  using M = models::Model<K>;

  MeasurementCost(const K& m, double sigma, bool offsets)
      : m_(m), inv_sigma_(1.0 / sigma), offsets_(offsets) {
    set_num_residuals(M::kRows);
    auto* sizes = mutable_parameter_block_sizes();
    sizes->push_back(3);
    for (int k = 0; k < M::kAnchors; ++k) sizes->push_back(3);
    if (offsets_)
      for (int k = 0; k < M::kAnchors; ++k) sizes->push_back(1);
  }

  bool Evaluate(const double* const* params, double* residuals, double** jacobians) const override {
    const Vec3 p(params[0][0], params[0][1], params[0][2]);
    models::AnchorPositions<K> a;
    for (int k = 0; k < M::kAnchors; ++k) a[static_cast<size_t>(k)] = Eigen::Map<const Vec3>(params[1 + k]);
    const auto pred = M::predict(m_, a, p);
    if (!pred.valid) return false;  // the tag on an anchor: Ceres rejects the step
    models::VecN<M::kRows> r = -models::residual(m_, pred.value);
    if (offsets_)
      for (int k = 0; k < M::kAnchors; ++k) r += M::range_bias(k) * params[1 + M::kAnchors + k][0];
    Eigen::Map<models::VecN<M::kRows>> res(residuals);
    res = r * inv_sigma_;
    if (jacobians == nullptr) return true;
    using Rows3 = Eigen::Matrix<double, M::kRows, 3, Eigen::RowMajor>;
    auto put3 = [&](double* out, const Eigen::Matrix<double, M::kRows, 3>& j) {
      if (out == nullptr) return;
      Eigen::Map<Rows3> map(out);
      map = j * inv_sigma_;
    };
    put3(jacobians[0], pred.tag);
    for (int k = 0; k < M::kAnchors; ++k) {
      put3(jacobians[1 + k], pred.anchor[static_cast<size_t>(k)]);
      if (offsets_ && jacobians[1 + M::kAnchors + k] != nullptr) {
        Eigen::Map<models::VecN<M::kRows>> map(jacobians[1 + M::kAnchors + k]);
        map = M::range_bias(k) * inv_sigma_;
      }
    }
    return true;
  }

 private:
  K m_;
  double inv_sigma_;
  bool offsets_;
};

}  // namespace rtls::calib
