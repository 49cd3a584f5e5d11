#include "rtls/track/anchor_bias.hpp"

namespace rtls::track {

bool add_bias_states(TrackState& s, int n_anchors, const AnchorBiasOptions& o, const TrackState* previous) {
  const int k = s.kinematic_size();
  if (n_anchors <= 0 || n_anchors > kMaxBiasStates || !o.enabled()) return false;
  const int n = k + n_anchors;
  StateVec x = StateVec::Zero(n);
  StateMat p = StateMat::Zero(n, n);
  x.head(k) = s.x.head(k);
  p.topLeftCorner(k, k) = s.P.topLeftCorner(k, k);
  const bool carry = previous != nullptr && previous->n_bias == n_anchors;
  for (int i = 0; i < n_anchors; ++i) {
    if (carry) {
      x(k + i) = previous->x(previous->bias_at + i);
      p(k + i, k + i) = previous->P(previous->bias_at + i, previous->bias_at + i);
    } else {
      p(k + i, k + i) = o.sigma * o.sigma;
    }
  }
  s.x = x;
  s.P = p;
  s.bias_at = k;
  s.n_bias = n_anchors;
  s.bias_walk = o.walk;
  return true;
}

double bias_of(const ScalarObs& o, const TrackState& s, const StateVec& x) {
  if (s.n_bias == 0) return 0.0;
  auto b = [&](int anchor) { return anchor >= 0 && anchor < s.n_bias ? x(s.bias_at + anchor) : 0.0; };
  switch (o.kind) {
    case ObsKind::kRange:
      return b(o.anchor_a);
    case ObsKind::kTdoa:
      return b(o.anchor_b) - b(o.anchor_a);
    case ObsKind::kAzimuth:
    case ObsKind::kElevation:
      return 0.0;
  }
  return 0.0;
}

void add_bias_jacobian(const ScalarObs& o, const TrackState& s, StateRow& h) {
  if (s.n_bias == 0) return;
  auto add = [&](int anchor, double v) {
    if (anchor >= 0 && anchor < s.n_bias) h(s.bias_at + anchor) += v;
  };
  if (o.kind == ObsKind::kRange) {
    add(o.anchor_a, 1.0);
  } else if (o.kind == ObsKind::kTdoa) {
    add(o.anchor_b, 1.0);
    add(o.anchor_a, -1.0);
  }
}

}  // namespace rtls::track
