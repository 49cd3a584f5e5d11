// The library's CRLB against a computation that shares nothing with it: the measurement functions are
// written here from their definitions (elevation through acos instead of atan2), differentiated by
// central finite differences, the TDOA covariance is built from the incidence matrix D as
// Q = D·diag(σ_arr²)·Dᵀ, and Q and F are inverted with a full-pivot LU.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "rtls/core/constants.hpp"
#include "rtls/quality/crlb.hpp"
#include "rtls/quality/measurement_set.hpp"

namespace rtls::quality {
namespace {

using MatX = Eigen::MatrixXd;

/// One scalar measurement function of p with its noise description.
struct Row {
  std::function<double(const Vec3&)> h;
  bool angle = false;  // azimuth: differences wrapped into (−π, π]
};

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

/// Central finite differences, step 1e-5 m.
MatX numerical_jacobian(const std::vector<Row>& rows, const Vec3& p) {
  const double h = 1e-5;
  MatX j(static_cast<Eigen::Index>(rows.size()), 3);
  for (size_t r = 0; r < rows.size(); ++r)
    for (int k = 0; k < 3; ++k) {
      Vec3 lo = p, hi = p;
      lo(k) -= h;
      hi(k) += h;
      double d = rows[r].h(hi) - rows[r].h(lo);
      if (rows[r].angle) d = wrap(d);
      j(static_cast<Eigen::Index>(r), k) = d / (2 * h);
    }
  return j;
}

/// The reference model of a set: rows in the library's order (ranges, TDOAs, azimuth/elevation pairs)
/// and Q assembled block by block.
struct Reference {
  std::vector<Row> rows;
  MatX q;
};

Reference build_reference(const AnchorSet& anchors, const std::vector<int>& toa,
                          const std::vector<double>& toa_sigma, int tdoa_ref,
                          const std::vector<int>& tdoa_others, double sigma_arrival,
                          const std::vector<int>& aoa, double aoa_sigma) {
  Reference ref;
  const auto n_rows = toa.size() + tdoa_others.size() + 2 * aoa.size();
  ref.q = MatX::Zero(static_cast<Eigen::Index>(n_rows), static_cast<Eigen::Index>(n_rows));
  Eigen::Index row = 0;
  for (size_t i = 0; i < toa.size(); ++i) {
    const Vec3 a = anchors.position(toa[i]);
    ref.rows.push_back({[a](const Vec3& p) { return std::sqrt((p - a).dot(p - a)); }});
    ref.q(row, row) = toa_sigma[i] * toa_sigma[i];
    ++row;
  }
  if (!tdoa_others.empty()) {
    // Incidence matrix over the arrivals: column 0 = reference, column k = tdoa_others[k−1].
    const auto nt = static_cast<Eigen::Index>(tdoa_others.size());
    MatX d = MatX::Zero(nt, nt + 1);
    const Vec3 a = anchors.position(tdoa_ref);
    for (Eigen::Index k = 0; k < nt; ++k) {
      const Vec3 b = anchors.position(tdoa_others[static_cast<size_t>(k)]);
      ref.rows.push_back(
          {[a, b](const Vec3& p) { return std::sqrt((p - b).dot(p - b)) - std::sqrt((p - a).dot(p - a)); }});
      d(k, 0) = -1.0;
      d(k, k + 1) = 1.0;
    }
    const MatX sigma = MatX::Identity(nt + 1, nt + 1) * sigma_arrival * sigma_arrival;
    ref.q.block(row, row, nt, nt) = d * sigma * d.transpose();
    row += nt;
  }
  for (int s : aoa) {
    const Vec3 c = anchors.position(s);
    ref.rows.push_back({[c](const Vec3& p) { return std::atan2(p.y() - c.y(), p.x() - c.x()); }, true});
    ref.rows.push_back({[c](const Vec3& p) { return std::acos((p.z() - c.z()) / (p - c).norm()); }});
    ref.q(row, row) = ref.q(row + 1, row + 1) = aoa_sigma * aoa_sigma;
    row += 2;
  }
  return ref;
}

/// F⁻¹ (dims × dims) along the independent path.
MatX reference_bound(const Reference& ref, const Vec3& p, int dims) {
  const MatX j = numerical_jacobian(ref.rows, p).leftCols(dims);
  const MatX f = j.transpose() * ref.q.fullPivLu().inverse() * j;
  return f.fullPivLu().inverse();
}

void expect_same_bound(const Crlb& lib, const MatX& expected, int dims, const std::string& what) {
  ASSERT_TRUE(lib.ok()) << what << ": " << lib.message;
  const MatX got = lib.cov.topLeftCorner(dims, dims);
  EXPECT_LT((got - expected).norm() / expected.norm(), 1e-6) << what << "\n" << got << "\nvs\n" << expected;
  EXPECT_NEAR(lib.rms, std::sqrt(expected.trace()), 1e-6 * std::sqrt(expected.trace())) << what;
  if (dims == 2) {
    EXPECT_EQ(lib.cov.row(2).norm(), 0.0);
    EXPECT_EQ(lib.sigma.z(), 0.0);
  }
}

struct Layout {
  const char* name;
  AnchorSet anchors;
  Vec3 lo, hi;  // box of the random points
};

std::vector<Layout> layouts() {
  std::vector<Layout> out;
  out.push_back(
      {"fire-rescue",
       AnchorSet(
           {{"A1", {0, 0, 2.85}, 0}, {"A2", {0, 4, 0.5}, 0}, {"A3", {4, 4, 0.5}, 0}, {"A4", {4, 0, 0.5}, 0}}),
       {0.3, 0.3, 0.2},
       {3.7, 3.7, 2.6}});
  std::vector<Anchor> room;
  for (int k = 0; k < 8; ++k)
    room.push_back({std::to_string(k), {(k & 1) ? 10.0 : 0.0, (k & 2) ? 8.0 : 0.0, (k & 4) ? 3.0 : 0.0}, 0});
  out.push_back({"room-10x8x3", AnchorSet(std::move(room)), {0.5, 0.5, 0.3}, {9.5, 7.5, 2.7}});
  return out;
}

std::vector<Vec3> random_points(const Layout& l, unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    const Vec3 t(u(rng), u(rng), u(rng));
    pts.push_back(l.lo + t.cwiseProduct(l.hi - l.lo));
  }
  return pts;
}

std::vector<int> all_indices(const AnchorSet& a) {
  std::vector<int> v;
  for (int i = 0; i < a.size(); ++i) v.push_back(i);
  return v;
}

TEST(IndependentFim, Toa) {
  for (const Layout& l : layouts()) {
    // Unequal sigmas, and a weight on one range: σ_eff = σ / sqrt(w).
    MeasurementSet set = toa_set(l.anchors, 0.0);
    std::vector<double> sigma_eff;
    for (size_t i = 0; i < set.ranges.size(); ++i) {
      set.ranges[i].sigma = 0.05 + 0.02 * static_cast<double>(i);
      sigma_eff.push_back(set.ranges[i].sigma);
    }
    set.ranges[1].weight = 4.0;
    sigma_eff[1] /= 2.0;
    const Reference ref = build_reference(l.anchors, all_indices(l.anchors), sigma_eff, 0, {}, 0.0, {}, 0.0);
    for (const Vec3& p : random_points(l, 11, 6))
      for (int dims : {3, 2})
        expect_same_bound(crlb(l.anchors, set.view(), p, NoiseModel{}, dims), reference_bound(ref, p, dims),
                          dims, std::string(l.name) + " toa dims " + std::to_string(dims));
  }
}

TEST(IndependentFim, TdoaCommonReference) {
  for (const Layout& l : layouts()) {
    const int ref_index = 2;
    const double sigma_arrival = 0.03;
    const MeasurementSet set = tdoa_set_common_reference(l.anchors, ref_index, sigma_arrival);
    std::vector<int> others;
    for (int i = 0; i < l.anchors.size(); ++i)
      if (i != ref_index) others.push_back(i);
    const Reference ref = build_reference(l.anchors, {}, {}, ref_index, others, sigma_arrival, {}, 0.0);
    for (const Vec3& p : random_points(l, 23, 6))
      for (int dims : {3, 2})
        expect_same_bound(crlb(l.anchors, set.view(), p, NoiseModel{}, dims), reference_bound(ref, p, dims),
                          dims, std::string(l.name) + " tdoa dims " + std::to_string(dims));
  }
}

TEST(IndependentFim, Aoa) {
  for (const Layout& l : layouts()) {
    const double sigma = deg2rad(1.0);
    const MeasurementSet set = aoa_set(l.anchors, sigma);
    const Reference ref = build_reference(l.anchors, {}, {}, 0, {}, 0.0, all_indices(l.anchors), sigma);
    for (const Vec3& p : random_points(l, 37, 6))
      expect_same_bound(crlb(l.anchors, set.view(), p, NoiseModel{}), reference_bound(ref, p, 3), 3,
                        std::string(l.name) + " aoa");
  }
}

TEST(IndependentFim, HybridAoaAndCorrelatedTdoa) {
  for (const Layout& l : layouts()) {
    const double sigma_arrival = 0.08;
    const double sigma_angle = deg2rad(2.0);
    // TDOA over every anchor against anchor 0; AoA at two of the anchors (sensors are anchors too).
    MeasurementSet set = tdoa_set_common_reference(l.anchors, 0, sigma_arrival);
    const std::vector<int> sensors = {1, 2};
    for (int s : sensors) set.aoas.push_back({.sensor = s, .elevation = 1.0, .sigma = sigma_angle});
    std::vector<int> others;
    for (int i = 1; i < l.anchors.size(); ++i) others.push_back(i);
    const Reference ref = build_reference(l.anchors, {}, {}, 0, others, sigma_arrival, sensors, sigma_angle);
    for (const Vec3& p : random_points(l, 41, 6))
      for (int dims : {3, 2})
        expect_same_bound(crlb(l.anchors, set.view(), p, NoiseModel{}, dims), reference_bound(ref, p, dims),
                          dims, std::string(l.name) + " hybrid dims " + std::to_string(dims));
  }
}

}  // namespace
}  // namespace rtls::quality
