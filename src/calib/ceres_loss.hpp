// The project's robust loss (models/robust_loss.hpp) as the Ceres loss of the same name and threshold,
// so calibration speaks the vocabulary of the solvers and trackers. Private to calib.
#pragma once

#include <ceres/loss_function.h>

#include "rtls/models/robust_loss.hpp"

namespace rtls::calib {

/// A new Ceres loss (the problem takes ownership), or nullptr for Loss::kNone (plain least squares).
/// scale is the threshold on the whitened residual, in σ: Ceres' `a` of HuberLoss / CauchyLoss /
/// TukeyLoss has that meaning.
inline ceres::LossFunction* make_ceres_loss(Loss loss, double scale) {
  switch (loss) {
    case Loss::kNone:
      return nullptr;
    case Loss::kHuber:
      return new ceres::HuberLoss(scale);
    case Loss::kCauchy:
      return new ceres::CauchyLoss(scale);
    case Loss::kTukey:
      return new ceres::TukeyLoss(scale);
  }
  return nullptr;
}

}  // namespace rtls::calib
