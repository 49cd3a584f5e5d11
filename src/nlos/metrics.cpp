#include "rtls/nlos/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace rtls::nlos {

int64_t Confusion::total() const {
  int64_t n = 0;
  for (const auto& row : cells_)
    for (int64_t v : row) n += v;
  return n;
}

double Confusion::accuracy() const {
  const int64_t n = total();
  if (n == 0) return 0.0;
  int64_t right = 0;
  for (int i = 0; i < kMaxClasses; ++i) right += cells_[static_cast<size_t>(i)][static_cast<size_t>(i)];
  return static_cast<double>(right) / static_cast<double>(n);
}

ClassScores Confusion::scores(ChannelClass c) const {
  const size_t k = index(c);
  int64_t predicted = 0, actual = 0;
  for (size_t i = 0; i < kMaxClasses; ++i) {
    predicted += cells_[i][k];
    actual += cells_[k][i];
  }
  ClassScores s;
  s.support = actual;
  const double tp = static_cast<double>(cells_[k][k]);
  s.precision = predicted > 0 ? tp / static_cast<double>(predicted) : 0.0;
  s.recall = actual > 0 ? tp / static_cast<double>(actual) : 0.0;
  s.f1 = s.precision + s.recall > 0.0 ? 2.0 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  return s;
}

double Confusion::macro_f1() const {
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < classes_; ++i) {
    const auto c = static_cast<ChannelClass>(i);
    int64_t predicted = 0;
    for (size_t t = 0; t < kMaxClasses; ++t) predicted += cells_[t][static_cast<size_t>(i)];
    const ClassScores s = scores(c);
    if (s.support == 0 && predicted == 0) continue;
    sum += s.f1;
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

void Confusion::merge(const Confusion& other) {
  for (size_t i = 0; i < kMaxClasses; ++i)
    for (size_t j = 0; j < kMaxClasses; ++j) cells_[i][j] += other.cells_[i][j];
}

double roc_auc(std::span<const double> score, std::span<const bool> positive) {
  std::vector<size_t> order(score.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return score[a] < score[b]; });
  // Sum of the positives' mid-ranks (1-based), ties sharing their average rank.
  double rank_sum = 0.0;
  size_t n_pos = 0;
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j < order.size() && score[order[j]] == score[order[i]]) ++j;
    const double mid = 0.5 * static_cast<double>(i + 1 + j);
    for (size_t t = i; t < j; ++t)
      if (positive[order[t]]) {
        rank_sum += mid;
        ++n_pos;
      }
    i = j;
  }
  const size_t n_neg = score.size() - n_pos;
  if (n_pos == 0 || n_neg == 0) return std::nan("");
  const double np = static_cast<double>(n_pos), nn = static_cast<double>(n_neg);
  return (rank_sum - np * (np + 1.0) / 2.0) / (np * nn);
}

}  // namespace rtls::nlos
