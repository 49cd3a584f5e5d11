#include "rtls/nlos/metrics.hpp"

#include <gtest/gtest.h>

namespace rtls::nlos {
namespace {

TEST(NlosMetrics, ScoresOfAKnownConfusionMatrix) {
  // rows = truth LOS/NLOS/MP: [8 1 1] [2 6 2] [0 3 7]
  const int cells[3][3] = {{8, 1, 1}, {2, 6, 2}, {0, 3, 7}};
  Confusion m;
  for (int t = 0; t < 3; ++t)
    for (int p = 0; p < 3; ++p)
      for (int k = 0; k < cells[t][p]; ++k) m.add(static_cast<ChannelClass>(t), static_cast<ChannelClass>(p));
  EXPECT_EQ(m.total(), 30);
  EXPECT_DOUBLE_EQ(m.accuracy(), 21.0 / 30);
  const ClassScores los = m.scores(ChannelClass::kLos);
  EXPECT_DOUBLE_EQ(los.precision, 0.8);
  EXPECT_DOUBLE_EQ(los.recall, 0.8);
  EXPECT_EQ(los.support, 10);
  const ClassScores nlos = m.scores(ChannelClass::kNlos);
  EXPECT_DOUBLE_EQ(nlos.precision, 0.6);
  EXPECT_DOUBLE_EQ(nlos.recall, 0.6);
  const ClassScores mp = m.scores(ChannelClass::kMp);
  EXPECT_DOUBLE_EQ(mp.precision, 0.7);
  EXPECT_DOUBLE_EQ(mp.recall, 0.7);
  EXPECT_DOUBLE_EQ(m.macro_f1(), (0.8 + 0.6 + 0.7) / 3);
  // Micro-averaged F1 is the accuracy: Σ TP / N both ways.
  Confusion twice;
  twice.merge(m);
  twice.merge(m);
  EXPECT_EQ(twice.total(), 60);
  EXPECT_DOUBLE_EQ(twice.accuracy(), m.accuracy());
}

TEST(NlosMetrics, BinaryProblemLeavesTheAbsentClassOutOfMacroF1) {
  Confusion m(2);
  m.add(ChannelClass::kLos, ChannelClass::kLos);
  m.add(ChannelClass::kNlos, ChannelClass::kLos);
  m.add(ChannelClass::kNlos, ChannelClass::kNlos);
  const double f_los = 2 * 0.5 * 1.0 / 1.5, f_nlos = 2 * 1.0 * 0.5 / 1.5;
  EXPECT_DOUBLE_EQ(m.macro_f1(), (f_los + f_nlos) / 2);
  EXPECT_EQ(m.at(ChannelClass::kNlos, ChannelClass::kLos), 1);
  Confusion empty;
  EXPECT_EQ(empty.accuracy(), 0.0);
  EXPECT_EQ(empty.macro_f1(), 0.0);
}

}  // namespace
}  // namespace rtls::nlos
