// Calibration's Ceres cost of a measurement (calib/model_cost.hpp): for every kind, residual and
// Jacobians of each parameter block (tag, anchors, range offsets) against central differences of its
// own Evaluate, and the residual against the solvers' linearised system at the same point.
#include "calib/model_cost.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "rtls/models/linear_system.hpp"

namespace rtls::calib {
namespace {

template <class K>
K sample();
template <>
RangeMeas sample<RangeMeas>() {
  return {.anchor = 0, .range = 4.0, .sigma = 0.1};
}
template <>
TdoaMeas sample<TdoaMeas>() {
  return {.anchor_a = 0, .anchor_b = 1, .ddiff = 0.7, .sigma = 0.2};
}
template <>
AoaMeas sample<AoaMeas>() {
  return {.sensor = 0, .azimuth = 0.4, .elevation = 1.3, .sigma = 0.02};
}
template <>
HeightMeas sample<HeightMeas>() {
  return {.z = 1.1, .sigma = 0.3};
}

template <class K>
void check_kind(std::mt19937_64& rng) {
  using M = models::Model<K>;
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  const K m = sample<K>();
  const MeasurementCost<K> cost(m, m.sigma, true);
  const auto& sizes = cost.parameter_block_sizes();
  ASSERT_EQ(sizes.size(), static_cast<size_t>(1 + 2 * M::kAnchors));
  std::vector<std::vector<double>> x;
  x.push_back({u(rng), u(rng), u(rng) + 5.0});  // tag well away from the anchors' region below
  for (int k = 0; k < M::kAnchors; ++k) x.push_back({u(rng), u(rng), u(rng) - 5.0});
  for (int k = 0; k < M::kAnchors; ++k) x.push_back({0.05 * (k + 1)});
  auto eval = [&](std::vector<std::vector<double>>& v, double* r, std::vector<std::vector<double>>* jac) {
    std::vector<const double*> params;
    for (auto& b : v) params.push_back(b.data());
    std::vector<double*> jp;
    if (jac != nullptr)
      for (size_t i = 0; i < v.size(); ++i) {
        (*jac)[i].assign(static_cast<size_t>(M::kRows * sizes[i]), 0.0);
        jp.push_back((*jac)[i].data());
      }
    return cost.Evaluate(params.data(), r, jac != nullptr ? jp.data() : nullptr);
  };
  double r[2] = {0, 0};
  std::vector<std::vector<double>> jac(x.size());
  ASSERT_TRUE(eval(x, r, &jac));
  const double h = 1e-6;
  for (size_t b = 0; b < x.size(); ++b)
    for (int c = 0; c < sizes[b]; ++c) {
      auto xp = x, xm = x;
      xp[b][static_cast<size_t>(c)] += h;
      xm[b][static_cast<size_t>(c)] -= h;
      double rp[2] = {0, 0}, rm[2] = {0, 0};
      ASSERT_TRUE(eval(xp, rp, nullptr));
      ASSERT_TRUE(eval(xm, rm, nullptr));
      for (int row = 0; row < M::kRows; ++row) {
        const double num = (rp[row] - rm[row]) / (2 * h);
        const double ana = jac[b][static_cast<size_t>(row * sizes[b] + c)];
        EXPECT_NEAR(ana, num, 1e-5 * (1.0 + std::abs(num))) << K::kName << " block " << b << " col " << c;
      }
    }
  // Without offsets the residual is −(z − h)/σ of the solvers' linearised system.
  std::vector<Anchor> list;
  for (int k = 0; k < M::kAnchors; ++k)
    list.push_back({std::to_string(k), Vec3(x[1 + k][0], x[1 + k][1], x[1 + k][2]), 0});
  const AnchorSet anchors(list);
  Epoch e;
  e.add(m);
  models::LinearSystem sys;
  models::linearize(anchors, e.view(), Vec3(x[0][0], x[0][1], x[0][2]), sys);
  const MeasurementCost<K> plain(m, m.sigma, false);
  std::vector<const double*> params;
  for (int b = 0; b <= M::kAnchors; ++b) params.push_back(x[static_cast<size_t>(b)].data());
  double rr[2] = {0, 0};
  ASSERT_TRUE(plain.Evaluate(params.data(), rr, nullptr));
  for (int row = 0; row < M::kRows; ++row)
    EXPECT_NEAR(rr[row], -sys.residual(row) / m.sigma, 1e-12) << K::kName;
}

TEST(ModelCost, EveryKindsJacobiansMatchDifferences) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial)
    std::apply([&](auto... k) { (check_kind<decltype(k)>(rng), ...); }, MeasurementKinds{});
}

TEST(ModelCost, TagOnTheAnchorIsAFailedEvaluation) {
  const MeasurementCost<RangeMeas> cost({.anchor = 0, .range = 1.0}, 0.1, false);
  const double p[3] = {1, 2, 3}, a[3] = {1, 2, 3};
  const double* params[2] = {p, a};
  double r = 0;
  EXPECT_FALSE(cost.Evaluate(params, &r, nullptr));
}

}  // namespace
}  // namespace rtls::calib
