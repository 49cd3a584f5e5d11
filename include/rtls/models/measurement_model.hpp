// The contract every measurement kind's model fulfils (one specialisation of Model<K> per kind, in the
// kind's own header; models/kinds.hpp gathers them). Generic code — linear systems, robust weights,
// tracker rows, the CRLB, calibration — calls only these members:
//
//   kRows, kAnchors                  rows of the kind, anchors it involves
//   anchors(m)      → array<int>     the anchor indices (order of the anchor Jacobians)
//   value(m)        → Vec<kRows>     the measured value z
//   predict(m, a, p)→ Prediction     h(p), ∂h/∂p and ∂h/∂a_k for the anchor positions a
//   kAngle[row]                      rows that are angles (residuals wrapped into (−π, π])
//   default_sigma(noise)             1σ of each row where the record gives none
//   check(m)        → message|null   the record's own values (finite, in range, distinct anchors)
//   possible(m, a)                   physical bound the tracker drops a row by (|ddiff| < baseline …)
//   range_bias(k)                    how a range bias of anchor k enters each row (tracker bias states)
//   kUnknownAnchor                   the message for an anchor index outside the AnchorSet
#pragma once

#include <array>
#include <cmath>

#include "rtls/core/anchor.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/core/types.hpp"
#include "rtls/models/noise_model.hpp"

namespace rtls::models {

/// Most anchors one measurement involves (a TDOA names two).
inline constexpr int kMaxAnchorsPerMeasurement = 2;

/// Wraps an angle difference into (−π, π].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

template <int N>
using VecN = Eigen::Matrix<double, N, 1>;

template <int Rows, int Anchors>
struct Prediction {
  VecN<Rows> value = VecN<Rows>::Zero();
  Eigen::Matrix<double, Rows, 3> tag = Eigen::Matrix<double, Rows, 3>::Zero();  ///< ∂h/∂p
  std::array<Eigen::Matrix<double, Rows, 3>, Anchors> anchor{};                 ///< ∂h/∂a_k
  bool valid = false;  ///< false where the model is undefined (tag on an anchor, above a sensor)
};

template <class K>
struct Model;  // specialised once per kind

template <class K>
using PredictionOf = Prediction<Model<K>::kRows, Model<K>::kAnchors>;
template <class K>
using AnchorPositions = std::array<Vec3, Model<K>::kAnchors>;

/// Positions of the anchors a measurement involves (indices must have been validated).
template <class K>
AnchorPositions<K> anchor_positions(const K& m, const AnchorSet& anchors) {
  AnchorPositions<K> out;
  const auto idx = Model<K>::anchors(m);
  for (size_t k = 0; k < idx.size(); ++k) out[k] = anchors.position(idx[k]);
  return out;
}

template <class K>
PredictionOf<K> predict(const K& m, const AnchorSet& anchors, const Vec3& p) {
  return Model<K>::predict(m, anchor_positions(m, anchors), p);
}

/// z − h of a measurement, its angle rows wrapped.
template <class K>
VecN<Model<K>::kRows> residual(const K& m, const VecN<Model<K>::kRows>& h) {
  VecN<Model<K>::kRows> r = Model<K>::value(m) - h;
  for (int i = 0; i < Model<K>::kRows; ++i)
    if (Model<K>::kAngle[static_cast<size_t>(i)]) r(i) = wrap_angle(r(i));
  return r;
}

/// 1σ of each row of a measurement after the default and its weight.
template <class K>
double sigma_of(const K& m, const NoiseModel& noise) {
  const double s = m.sigma > 0.0 ? m.sigma : Model<K>::default_sigma(noise);
  return s / std::sqrt(m.weight);
}

}  // namespace rtls::models
