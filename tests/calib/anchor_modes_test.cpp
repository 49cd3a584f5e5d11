#include "rtls/calib/anchor_modes.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace rtls::calib {
namespace {

// P = S V diag(1/(1+λ)) Vᵀ S: the posterior of a prior S² updated by data of whitened information V λ Vᵀ.
Eigen::MatrixXd posterior(const Eigen::VectorXd& s, const Eigen::MatrixXd& v, const Eigen::VectorXd& lambda) {
  const Eigen::VectorXd var = (1.0 + lambda.array()).inverse().matrix();
  return s.asDiagonal() * v * var.asDiagonal() * v.transpose() * s.asDiagonal();
}

TEST(AnchorModes, DiagonalCaseHasKnownRatiosAndProjection) {
  const Eigen::Vector2d s(0.3, 0.3);
  const Eigen::MatrixXd p = posterior(s, Eigen::Matrix2d::Identity(), Eigen::Vector2d(4.0, 0.25));
  const auto m = anchor_modes(p, s);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(m->ratio[0], 0.25, 1e-12);
  EXPECT_NEAR(m->ratio[1], 4.0, 1e-12);
  EXPECT_NEAR(std::abs(m->basis(1, 0)), 1.0, 1e-12);  // the weak mode is the second coordinate
  const std::vector<bool> strong{false, true};        // modes in ascending λ: keep the λ = 4 one
  const Eigen::VectorXd moved = project_move(*m, Eigen::Vector2d(0.1, 0.2), strong);
  EXPECT_NEAR(moved[0], 0.1, 1e-12);
  EXPECT_NEAR(moved[1], 0.0, 1e-12);
  const Eigen::MatrixXd c = mode_covariance(*m, Eigen::Vector2d(1.0, 1.0 / 5));
  EXPECT_NEAR(c(0, 0), 0.09 / 5, 1e-12);  // posterior along the kept mode
  EXPECT_NEAR(c(1, 1), 0.09, 1e-12);      // the prior along the held one
  EXPECT_NEAR(c(0, 1), 0.0, 1e-12);
  EXPECT_TRUE(project_move(*m, Eigen::Vector2d(0.1, 0.2), {true, true}).isApprox(Eigen::Vector2d(0.1, 0.2)));
  // λ = 4 from 100 measurements of σ = 0.15 under a 0.3 m prior: information 4/0.09 per m², i.e.
  // 0.15·sqrt(4 / (0.09·100)) = 0.1 m of RMS measurement change per metre of move.
  const Eigen::VectorXd s100 = mode_sensitivity(*m, 100, 0.15);
  EXPECT_NEAR(s100[1], 0.1, 1e-12);
  EXPECT_NEAR(s100[0], 0.15 * std::sqrt(0.25 / 9.0), 1e-12);
}

TEST(AnchorModes, RotatedModesUnderUnequalPriorsAreRecovered) {
  const Eigen::Vector3d s(0.1, 0.2, 0.3);
  const Eigen::Matrix3d v = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d lambda(0.0, 2.0, 50.0);  // an unseen (gauge) mode, a weak one, a strong one
  const auto m = anchor_modes(posterior(s, v, lambda), s);
  ASSERT_TRUE(m.has_value());
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(m->ratio[j], lambda[j], 1e-9);
    EXPECT_NEAR(std::abs(m->basis.col(j).dot(v.col(j))), 1.0, 1e-9);
  }
  // A move of 2 along the strong whitened mode plus 3 along the weak one keeps only the strong part.
  const Eigen::Vector3d strong = s.asDiagonal() * v.col(2), weak = s.asDiagonal() * v.col(1);
  EXPECT_TRUE(project_move(*m, 2 * strong + 3 * weak, {false, false, true}).isApprox(2 * strong, 1e-9));
  EXPECT_TRUE(
      project_move(*m, 2 * strong + 3 * weak, {true, true, true}).isApprox(2 * strong + 3 * weak, 1e-9));
  // Along a whitened mode v the physical direction is S v / |S v|, with information λ / |S v|².
  const double len2 = s.cwiseProduct(v.col(2)).squaredNorm();
  EXPECT_NEAR(mode_sensitivity(*m, 10, 0.2)[2], 0.2 * std::sqrt(50.0 / (len2 * 10)), 1e-9);
}

TEST(AnchorModes, RefusesInconsistentInput) {
  const Eigen::Vector2d s(0.3, 0.3);
  EXPECT_FALSE(anchor_modes(Eigen::Matrix3d::Identity(), s).has_value());              // size
  EXPECT_FALSE(anchor_modes(Eigen::Matrix2d::Identity(), Eigen::Vector2d(0.3, 0)));    // σ = 0
  EXPECT_FALSE(anchor_modes(Eigen::Vector2d(1, -1).asDiagonal().toDenseMatrix(), s));  // indefinite
  Eigen::Matrix2d nan = Eigen::Matrix2d::Identity();
  nan(0, 1) = std::nan("");
  EXPECT_FALSE(anchor_modes(nan, s).has_value());
}

}  // namespace
}  // namespace rtls::calib
