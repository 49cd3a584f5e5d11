// Per-anchor range bias states: an option of the EKF / UKF that appends one constant-plus-random-walk
// bias per anchor to the kinematic state, so that a filter learns the offsets real anchors read with
// (antenna delay residue, the antenna pattern, a cable; UTIL's anchor 7 reads 0.15 m long) while it
// tracks, instead of bending the track to explain them.
//
//   range  r = |p − a_i| + b_i             TDOA  d = |p − a_B| − |p − a_A| + b_B − b_A
//   prior  b_i ~ N(0, σ_b²);   between epochs b_i ← b_i + w,  w ~ N(0, q_b Δt)
//
// TDOAs see only differences, so the common mode of the biases stays at its prior: it is a gauge,
// not an error (it never reaches the position). Biases are kept across re-initialisations of the
// track: they belong to the site, not to the current fit. Angles (AoA rows) carry no bias.
#pragma once

#include <array>

#include "rtls/track/observation.hpp"
#include "rtls/track/state.hpp"

namespace rtls::track {

/// Most anchors that can have a bias state (bounds the state size; see state.hpp).
inline constexpr int kMaxBiasStates = kMaxState - kMaxKinematic;

struct AnchorBiasOptions {
  double sigma = 0.0;  ///< m, prior 1σ of every bias; 0 = no bias states
  double walk = 0.0;   ///< m²/s, random-walk density q_b (0 = constant biases)
  bool enabled() const { return sigma > 0.0; }
};

/// Appends n_anchors bias states to a kinematic state. If `previous` has bias states for the same
/// anchors, their estimates and variances are carried over (cross-covariances are dropped); else
/// every bias starts at 0 with variance σ_b². False (state untouched) if n_anchors is out of range.
bool add_bias_states(TrackState& s, int n_anchors, const AnchorBiasOptions& o, const TrackState* previous);

/// One bias state a row depends on: its index in the state vector and its coefficient (+1 / −1).
struct BiasTerm {
  int state = 0;
  double coefficient = 0.0;
};
using BiasTerms = std::array<BiasTerm, models::kMaxAnchorsPerMeasurement>;

/// The bias states of a row (none without bias states or for angles); returns how many are in out.
int bias_terms(const ScalarObs& o, const TrackState& s, BiasTerms& out);

/// The bias part of a row's prediction at state vector x: b_a (range), b_B − b_A (TDOA), 0 (angles).
double bias_of(const ScalarObs& o, const TrackState& s, const StateVec& x);

/// Adds the row's ∂h/∂b entries (+1 / −1) to a Jacobian row over the full state.
void add_bias_jacobian(const ScalarObs& o, const TrackState& s, StateRow& h);

}  // namespace rtls::track
