// Every registered kind's Jacobians — ∂h/∂tag and ∂h/∂anchor for each anchor it involves — against
// central differences of its own prediction, at random well-conditioned points; the stacked anchor
// Jacobian of a whole epoch against differences of linearize(); and the generic walks (anchors of a set,
// measurement index) on a mixed epoch.
#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "rtls/models/kinds.hpp"
#include "rtls/models/linear_system.hpp"

namespace rtls::models {
namespace {

// A record of kind K whose anchors are 0 … kAnchors − 1 (values do not matter for the Jacobians).
template <class K>
K sample();
template <>
RangeMeas sample<RangeMeas>() {
  return {.anchor = 0, .range = 3.0};
}
template <>
TdoaMeas sample<TdoaMeas>() {
  return {.anchor_a = 0, .anchor_b = 1, .ddiff = 0.5};
}
template <>
AoaMeas sample<AoaMeas>() {
  return {.sensor = 0, .azimuth = 0.3, .elevation = 1.2};
}

template <>
HeightMeas sample<HeightMeas>() {
  return {.z = 1.0};
}

constexpr double kStep = 1e-6;

template <class K>
void check_kind(std::mt19937_64& rng) {
  using M = Model<K>;
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  const K m = sample<K>();
  for (int trial = 0; trial < 50; ++trial) {
    AnchorPositions<K> a;
    for (auto& x : a) x = Vec3(u(rng), u(rng), u(rng));
    const Vec3 p(u(rng), u(rng), u(rng));
    bool near = false;  // keep clear of the model's singular points (on an anchor, above a sensor)
    for (const auto& x : a) near = near || (p - x).norm() < 0.5 || Vec3(p - x).head<2>().norm() < 0.5;
    if (near) continue;
    const auto pred = M::predict(m, a, p);
    ASSERT_TRUE(pred.valid) << K::kName;
    // h(x + δ) − h(x − δ) with the angle rows wrapped, as the solvers take residuals.
    auto diff = [&](const auto& plus, const auto& minus) {
      VecN<M::kRows> d = plus.value - minus.value;
      for (int r = 0; r < M::kRows; ++r)
        if (M::kAngle[static_cast<size_t>(r)]) d(r) = wrap_angle(d(r));
      return VecN<M::kRows>(d / (2 * kStep));
    };
    for (int c = 0; c < 3; ++c) {
      const Vec3 e = Vec3::Unit(c) * kStep;
      const auto num = diff(M::predict(m, a, p + e), M::predict(m, a, p - e));
      EXPECT_LT((num - pred.tag.col(c)).norm(), 1e-6 * (1.0 + num.norm())) << K::kName << " ∂h/∂p col " << c;
      for (size_t k = 0; k < a.size(); ++k) {
        auto ap = a, am = a;
        ap[k] += e;
        am[k] -= e;
        const auto nk = diff(M::predict(m, ap, p), M::predict(m, am, p));
        EXPECT_LT((nk - pred.anchor[k].col(c)).norm(), 1e-6 * (1.0 + nk.norm()))
            << K::kName << " ∂h/∂anchor " << k << " col " << c;
      }
    }
  }
}

TEST(Jacobians, EveryKindMatchesCentralDifferences) {
  std::mt19937_64 rng(7);
  std::apply([&](auto... k) { (check_kind<decltype(k)>(rng), ...); }, MeasurementKinds{});
}

AnchorSet five_anchors() {
  return AnchorSet({{"a", {0, 0, 3}, 0},
                    {"b", {8, 0, 2.5}, 0},
                    {"c", {8, 6, 3}, 0},
                    {"d", {0, 6, 1}, 0},
                    {"e", {4, 3, 0.2}, 0}});
}

Epoch mixed_epoch() {
  Epoch e;
  e.ranges = {{.anchor = 1, .range = 5}, {.anchor = 3, .range = 4}};
  e.tdoas = {{.anchor_a = 0, .anchor_b = 2, .ddiff = 0.3}, {.anchor_a = 0, .anchor_b = 4, .ddiff = -0.2}};
  e.aoas = {{.sensor = 2, .azimuth = 2.0, .elevation = 1.8}};
  return e;
}

TEST(Jacobians, StackedAnchorJacobianMatchesDifferencesOfTheLinearisedSystem) {
  const AnchorSet anchors = five_anchors();
  const Epoch e = mixed_epoch();
  const Vec3 p(3.1, 2.2, 1.4);
  Eigen::MatrixXd ja;
  anchor_jacobian(anchors, e.view(), p, ja);
  ASSERT_EQ(ja.rows(), e.view().rows());
  ASSERT_EQ(ja.cols(), 3 * anchors.size());
  // r = z − h, so ∂h/∂a = −∂r/∂a.
  for (int i = 0; i < anchors.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      std::vector<Anchor> plus(anchors.all().begin(), anchors.all().end()), minus = plus;
      plus[static_cast<size_t>(i)].position(c) += kStep;
      minus[static_cast<size_t>(i)].position(c) -= kStep;
      LinearSystem sp, sm;
      linearize(AnchorSet(plus), e.view(), p, sp);
      linearize(AnchorSet(minus), e.view(), p, sm);
      const Eigen::VectorXd num = -(sp.residual - sm.residual) / (2 * kStep);
      EXPECT_LT((num - ja.col(3 * i + c)).norm(), 1e-6) << "anchor " << i << " coordinate " << c;
    }
}

TEST(Kinds, WalksVisitEveryMeasurementAndAnchorInRowOrder) {
  const Epoch e = mixed_epoch();
  std::vector<int> order;
  for_each_anchor(e, [&](int a) { order.push_back(a); });
  EXPECT_EQ(order, (std::vector<int>{1, 3, 0, 2, 0, 4, 2}));
  order.clear();
  for_each_anchor(
      e, [&](int a) { order.push_back(a); }, 0b10110);  // the first range and second TDOA off
  EXPECT_EQ(order, (std::vector<int>{3, 0, 2, 2}));
  int last = -1;
  for_each_measurement(e, [&](const auto&, int index) { EXPECT_EQ(index, ++last); });
  EXPECT_EQ(last + 1, e.count());
  EXPECT_EQ(e.view().rows(), 2 + 2 + 2);
  // Any of the kinds goes into an epoch through one entry point.
  Epoch f;
  for_each_measurement(e, [&](const auto& x, int) { f.add(x); });
  EXPECT_EQ(f.count(), e.count());
  EXPECT_EQ(f.aoas.size(), 1u);
}

}  // namespace
}  // namespace rtls::models
