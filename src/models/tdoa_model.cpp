#include "rtls/models/tdoa_model.hpp"

namespace rtls::models {

// Per-anchor arrival variance: each difference splits its variance equally between its two anchors; an
// anchor used by several differences takes the mean of their halves.
void Model<TdoaMeas>::correlate(std::span<const TdoaMeas> tdoas, int first, const NoiseModel& noise,
                                RowsSquare& q) {
  const int nt = static_cast<int>(tdoas.size());
  if (noise.tdoa_noise != TdoaNoise::kCorrelated || nt < 2) return;
  // From the variances as given (the diagonal is overwritten below, so they are kept aside).
  const RowsVec original = q.diagonal().segment(first, nt);
  auto var = [&](int anchor) {
    double sum = 0.0;
    int count = 0;
    for (int k = 0; k < nt; ++k) {
      const auto& d = tdoas[static_cast<size_t>(k)];
      if (d.anchor_a == anchor || d.anchor_b == anchor) {
        sum += 0.5 * original(k);
        ++count;
      }
    }
    return sum / count;
  };
  for (int i = 0; i < nt; ++i) {
    const auto& di = tdoas[static_cast<size_t>(i)];
    q(first + i, first + i) = var(di.anchor_a) + var(di.anchor_b);
  }
  for (int i = 0; i < nt; ++i) {
    const auto& di = tdoas[static_cast<size_t>(i)];
    for (int j = i + 1; j < nt; ++j) {
      const auto& dj = tdoas[static_cast<size_t>(j)];
      // D row of a difference: +1 at B, −1 at A.
      double c = 0.0;
      if (di.anchor_a == dj.anchor_a) c += var(di.anchor_a);
      if (di.anchor_b == dj.anchor_b) c += var(di.anchor_b);
      if (di.anchor_a == dj.anchor_b) c -= var(di.anchor_a);
      if (di.anchor_b == dj.anchor_a) c -= var(di.anchor_b);
      q(first + i, first + j) = c;
      q(first + j, first + i) = c;
    }
  }
}

}  // namespace rtls::models
