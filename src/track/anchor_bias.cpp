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

int bias_terms(const ScalarObs& o, const TrackState& s, BiasTerms& out) {
  int n = 0;
  if (s.n_bias == 0) return 0;
  for (size_t k = 0; k < o.anchors.size(); ++k) {
    const int anchor = o.anchors[k];
    if (anchor >= 0 && anchor < s.n_bias && o.bias[k] != 0.0)
      out[static_cast<size_t>(n++)] = BiasTerm{s.bias_at + anchor, o.bias[k]};
  }
  return n;
}

double bias_of(const ScalarObs& o, const TrackState& s, const StateVec& x) {
  BiasTerms t;
  const int n = bias_terms(o, s, t);
  double out = 0.0;
  for (int i = 0; i < n; ++i)
    out += t[static_cast<size_t>(i)].coefficient * x(t[static_cast<size_t>(i)].state);
  return out;
}

void add_bias_jacobian(const ScalarObs& o, const TrackState& s, StateRow& h) {
  BiasTerms t;
  const int n = bias_terms(o, s, t);
  for (int i = 0; i < n; ++i) h(t[static_cast<size_t>(i)].state) += t[static_cast<size_t>(i)].coefficient;
}

}  // namespace rtls::track
