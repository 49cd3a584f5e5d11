// TDOA CRLB in the fire-rescue geometry (docs: tdoa-wls-crlb-autopositioning.md §0.1, §4, TC-9..TC-12):
// correlated common-reference noise, reference invariance, the printed values, scaling, and the
// paper's eq. (34) for comparison.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "rtls/core/constants.hpp"
#include "rtls/quality/crlb.hpp"
#include "rtls/quality/measurement_set.hpp"
#include "rtls/quality/paper_eq34.hpp"

namespace rtls::quality {
namespace {

AnchorSet fire_rescue_anchors() {
  return AnchorSet(
      {{"A1", {0, 0, 2.85}, 0}, {"A2", {0, 4, 0.5}, 0}, {"A3", {4, 4, 0.5}, 0}, {"A4", {4, 0, 0.5}, 0}});
}

struct TestPoint {
  Vec3 p;
  double rms;       // correct bound, per unit σ
  Vec3 sigma;       // per-axis, per unit σ
  double paper[3];  // eq. (34) with reference A1, A2, A3
};

// §4.3 table of the notes.
const TestPoint kPoints[] = {
    {{1.50, 1.40, 0.80}, 3.316, {1.254, 1.250, 2.803}, {4.371, 4.065, 3.664}},
    {{2.60, 2.80, 1.20}, 3.046, {0.952, 1.036, 2.702}, {3.491, 3.790, 3.946}},
    {{1.90, 2.10, 1.60}, 3.000, {1.041, 1.108, 2.586}, {3.820, 3.725, 3.523}},
    {{1.30, 1.70, 1.80}, 3.228, {1.154, 1.256, 2.741}, {4.311, 4.075, 3.504}},
};

constexpr double kTableTol = 0.0005;

Mat3 centred_form(const AnchorSet& anchors, const Vec3& p, double sigma) {
  Vec3 mean = Vec3::Zero();
  for (int i = 0; i < anchors.size(); ++i) mean += (p - anchors.position(i)).normalized();
  mean /= anchors.size();
  Mat3 f = Mat3::Zero();
  for (int i = 0; i < anchors.size(); ++i) {
    const Vec3 d = (p - anchors.position(i)).normalized() - mean;
    f += d * d.transpose();
  }
  return f / (sigma * sigma);
}

double rel_diff(const Mat3& a, const Mat3& b) { return (a - b).norm() / b.norm(); }

TEST(TdoaCrlb, Tc9FisherIsTheSameForEveryReferenceAndEqualsTheCentredForm) {
  const AnchorSet anchors = fire_rescue_anchors();
  const NoiseModel noise;  // kCorrelated
  for (double sigma : {1.0, 0.013}) {
    for (const auto& tp : kPoints) {
      const Mat3 centred = centred_form(anchors, tp.p, sigma);
      Mat3 first;
      for (int ref = 0; ref < anchors.size(); ++ref) {
        const MeasurementSet set = tdoa_set_common_reference(anchors, ref, sigma);
        const Fisher f = fisher_information(anchors, set.view(), tp.p, noise);
        ASSERT_EQ(f.status, CrlbStatus::kOk) << f.message;
        EXPECT_FALSE(f.redundant_tdoa);
        EXPECT_LT(rel_diff(f.information, centred), 1e-12) << "ref " << ref;
        if (ref == 0) first = f.information;
        EXPECT_LT(rel_diff(f.information, first), 1e-12) << "ref " << ref;
      }
    }
  }
}

TEST(TdoaCrlb, Tc9PaperFormDiffersAndDependsOnTheReference) {
  const AnchorSet anchors = fire_rescue_anchors();
  const Vec3 p = kPoints[0].p;
  const Mat3 correct = centred_form(anchors, p, 1.0);
  const Mat3 paper1 = tdoa_fim_paper_eq34(anchors, 0, p, 1.0);
  const Mat3 paper2 = tdoa_fim_paper_eq34(anchors, 1, p, 1.0);
  EXPECT_GT(rel_diff(paper1, correct), 0.05);
  EXPECT_GT(rel_diff(paper2, paper1), 0.05);
}

TEST(TdoaCrlb, Tc10BoundAndPerAxisValuesInTheAssumedGeometry) {
  const AnchorSet anchors = fire_rescue_anchors();
  const MeasurementSet set = tdoa_set_common_reference(anchors, 0, 1.0);
  for (const auto& tp : kPoints) {
    const Crlb b = crlb(anchors, set.view(), tp.p, NoiseModel{});
    ASSERT_TRUE(b.ok()) << b.message;
    EXPECT_EQ(b.rows, 3);
    EXPECT_NEAR(b.rms, tp.rms, kTableTol);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.sigma(k), tp.sigma(k), kTableTol) << "axis " << k;
    EXPECT_NEAR(b.rms * b.rms, b.sigma.squaredNorm(), 1e-12);
    // z dominates: a single elevated anchor.
    EXPECT_EQ(b.weak_direction.cwiseAbs().maxCoeff(), std::abs(b.weak_direction.z()));
  }
}

TEST(TdoaCrlb, Tc10PaperEq34Values) {
  const AnchorSet anchors = fire_rescue_anchors();
  for (const auto& tp : kPoints)
    for (int ref = 0; ref < 3; ++ref) {
      const Crlb b = crlb_from_fisher(tdoa_fim_paper_eq34(anchors, ref, tp.p, 1.0));
      ASSERT_TRUE(b.ok());
      EXPECT_NEAR(b.rms, tp.paper[ref], kTableTol) << "ref A" << ref + 1;
    }
}

TEST(TdoaCrlb, PaperEq34IsNotABoundItCanBeBelowTheTrueBound) {
  // Outside the footprint, reference A3: the paper's "bound" promises 10.24 where no unbiased estimator
  // can do better than 12.88 (per unit σ). F_paper − F is indefinite, so either direction happens.
  const AnchorSet anchors = fire_rescue_anchors();
  const Vec3 p(-1.0, -1.0, 3.0);
  const Crlb correct = crlb(anchors, tdoa_set_common_reference(anchors, 2, 1.0).view(), p, NoiseModel{});
  const Crlb paper = crlb_from_fisher(tdoa_fim_paper_eq34(anchors, 2, p, 1.0));
  ASSERT_TRUE(correct.ok() && paper.ok());
  EXPECT_NEAR(correct.rms, 12.879, 0.001);
  EXPECT_NEAR(paper.rms, 10.242, 0.001);
  const Eigen::SelfAdjointEigenSolver<Mat3> diff(paper.information - correct.information);
  EXPECT_LT(diff.eigenvalues()(0), 0.0);
  EXPECT_GT(diff.eigenvalues()(2), 0.0);
}

TEST(TdoaCrlb, PaperEq34IsTheIndependentNoiseModel) {
  // The paper's FIM is what the library gives when the differences are declared independent.
  const AnchorSet anchors = fire_rescue_anchors();
  NoiseModel independent;
  independent.tdoa_noise = TdoaNoise::kIndependent;
  for (const auto& tp : kPoints)
    for (int ref = 0; ref < anchors.size(); ++ref) {
      const MeasurementSet set = tdoa_set_common_reference(anchors, ref, 0.02);
      const Fisher f = fisher_information(anchors, set.view(), tp.p, independent);
      ASSERT_EQ(f.status, CrlbStatus::kOk);
      EXPECT_LT(rel_diff(f.information, tdoa_fim_paper_eq34(anchors, ref, tp.p, 0.02)), 1e-12);
    }
}

TEST(TdoaCrlb, PaperEq34RejectsBadArguments) {
  const AnchorSet anchors = fire_rescue_anchors();
  EXPECT_FALSE(tdoa_fim_paper_eq34(anchors, 4, kPoints[0].p, 1.0).allFinite());
  EXPECT_FALSE(tdoa_fim_paper_eq34(anchors, -1, kPoints[0].p, 1.0).allFinite());
  EXPECT_FALSE(tdoa_fim_paper_eq34(anchors, 0, kPoints[0].p, 0.0).allFinite());
  EXPECT_FALSE(tdoa_fim_paper_eq34(anchors, 0, anchors.position(2), 1.0).allFinite());
}

TEST(TdoaCrlb, Tc11BoundIsLinearInSigma) {
  const AnchorSet anchors = fire_rescue_anchors();
  const Vec3 p = kPoints[1].p;
  const Crlb unit = crlb(anchors, tdoa_set_common_reference(anchors, 0, 1.0).view(), p, NoiseModel{});
  for (double sigma : {1e-3, 0.0151, 0.25, 7.0}) {
    const Crlb b = crlb(anchors, tdoa_set_common_reference(anchors, 0, sigma).view(), p, NoiseModel{});
    ASSERT_TRUE(b.ok());
    EXPECT_NEAR(b.rms / sigma, unit.rms, 1e-12 * unit.rms);
    EXPECT_LT((b.cov / (sigma * sigma) - unit.cov).norm(), 1e-12 * unit.cov.norm());
  }
}

TEST(TdoaCrlb, Tc11SigmaThatGivesTheClaimedFiveCentimetres) {
  const AnchorSet anchors = fire_rescue_anchors();
  const double correct_cm[] = {1.51, 1.64, 1.67, 1.55};
  const double paper_cm[] = {1.14, 1.43, 1.31, 1.16};
  const MeasurementSet set = tdoa_set_common_reference(anchors, 0, 1.0);
  for (int i = 0; i < 4; ++i) {
    const Crlb b = crlb(anchors, set.view(), kPoints[i].p, NoiseModel{});
    EXPECT_NEAR(100.0 * 0.05 / b.rms, correct_cm[i], 0.005);
    const Crlb pb = crlb_from_fisher(tdoa_fim_paper_eq34(anchors, 0, kPoints[i].p, 1.0));
    EXPECT_NEAR(100.0 * 0.05 / pb.rms, paper_cm[i], 0.005);
  }
}

TEST(TdoaCrlb, Tc12TdcQuantisationAlone) {
  const double lsb_s = 25e-12;
  EXPECT_NEAR(lsb_s * kSpeedOfLightVacuum * 1e3, 7.4948, 5e-5);  // mm
  const double sigma_t = lsb_s / std::sqrt(12.0);
  EXPECT_NEAR(sigma_t * 1e12, 7.217, 5e-4);
  const double sigma_m = sigma_t * kSpeedOfLightVacuum;
  EXPECT_NEAR(sigma_m * 1e3, 2.16, 5e-3);
  const AnchorSet anchors = fire_rescue_anchors();
  const MeasurementSet set = tdoa_set_common_reference(anchors, 0, sigma_m);
  const double expected_mm[] = {7.2, 6.6, 6.5, 7.0};
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(crlb(anchors, set.view(), kPoints[i].p, NoiseModel{}).rms * 1e3, expected_mm[i], 0.05);
}

TEST(TdoaCrlb, AllPairsWithCorrelatedNoiseEqualsTheCommonReference) {
  // Six differences of four arrivals: Q has rank 3; the pseudo-inverse gives the same information.
  const AnchorSet anchors = fire_rescue_anchors();
  const MeasurementSet all = tdoa_set_all_pairs(anchors, 0.05);
  ASSERT_EQ(all.tdoas.size(), 6u);
  for (const auto& tp : kPoints) {
    const Fisher f = fisher_information(anchors, all.view(), tp.p, NoiseModel{});
    ASSERT_EQ(f.status, CrlbStatus::kOk);
    EXPECT_TRUE(f.redundant_tdoa);
    EXPECT_LT(rel_diff(f.information, centred_form(anchors, tp.p, 0.05)), 1e-9);
  }
  // Declared independent, the six pairs would claim more information than four arrivals hold.
  NoiseModel independent;
  independent.tdoa_noise = TdoaNoise::kIndependent;
  const Crlb wrong = crlb(anchors, all.view(), kPoints[0].p, independent);
  const Crlb right = crlb(anchors, all.view(), kPoints[0].p, NoiseModel{});
  EXPECT_LT(wrong.rms, right.rms);
}

}  // namespace
}  // namespace rtls::quality
