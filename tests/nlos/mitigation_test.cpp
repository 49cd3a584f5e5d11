#include "rtls/nlos/mitigation.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "rtls/solve/solvers.hpp"

namespace rtls::nlos {
namespace {

Judgement judged(ChannelClass c, double p_los, double bias = kNaN) {
  Judgement j;
  j.known = true;
  j.cls = c;
  j.p = {p_los, c == ChannelClass::kMp ? 0.0 : 1.0 - p_los, c == ChannelClass::kMp ? 1.0 - p_los : 0.0};
  j.bias = bias;
  return j;
}
const Judgement kLos = judged(ChannelClass::kLos, 0.95);

// Six anchors of a 10 × 8 × 3 m room, a tag inside, exact ranges except one that an obstacle
// lengthens by 1.2 m (its true bias).
struct Room {
  AnchorSet anchors;
  Vec3 truth{3.0, 4.5, 1.2};
  std::vector<RangeMeas> ranges;
  Room() {
    const Vec3 at[] = {{0, 0, 2.8}, {10, 0, 0.3}, {10, 8, 2.8}, {0, 8, 0.3}, {5, 0, 1.5}, {5, 8, 2.2}};
    for (int i = 0; i < 6; ++i) {
      anchors.add({"A" + std::to_string(i), at[i]});
      RangeMeas r;
      r.anchor = i;
      r.range = (at[i] - truth).norm() + (i == 2 ? 1.2 : 0.0);
      r.sigma = 0.1;
      ranges.push_back(r);
    }
  }
  double error(const std::vector<RangeMeas>& list) const {
    SolveOptions o;
    const SolveResult r = solve_gn(anchors, MeasurementView(list), o);
    EXPECT_TRUE(r.ok());
    return (r.p - truth).norm();
  }
};

std::vector<Judgement> one_nlos(double bias = kNaN) {
  std::vector<Judgement> j(6, kLos);
  j[2] = judged(ChannelClass::kNlos, 0.1, bias);
  return j;
}

TEST(Mitigation, WeightIsAlgorithmTwoOnTheInformation) {
  // r = 4, one NLOS: rows 31/96 (LOS) and 1/32 (NLOS); the NLOS information falls by (3/31)².
  std::vector<RangeMeas> four(4);
  for (auto& r : four) r.weight = 2.0;
  std::vector<Judgement> j(4, kLos);
  j[1] = judged(ChannelClass::kNlos, 0.2);
  const MitigationSummary s = mitigate(four, j, {});
  EXPECT_DOUBLE_EQ(four[0].weight, 2.0);
  EXPECT_DOUBLE_EQ(four[1].weight, 2.0 * 9.0 / 961.0);
  EXPECT_EQ(s.judged, 4);
  EXPECT_EQ(s.nlos, 1);
  EXPECT_EQ(s.down_weighted, 1);
  // An unknown judgement counts as LOS and is left alone; all LOS changes nothing.
  std::vector<RangeMeas> two(2);
  const Judgement unknown;
  const MitigationSummary t = mitigate(two, std::vector<Judgement>{unknown, kLos}, {});
  EXPECT_EQ(two[0].weight, 1.0);
  EXPECT_EQ(two[1].weight, 1.0);
  EXPECT_EQ(t.judged, 1);
  EXPECT_EQ(t.down_weighted, 0);
}

TEST(Mitigation, ScaleFollowsTheProbabilityOfLos) {
  std::vector<TdoaMeas> list(3);
  MitigationOptions o;
  o.mode = Mitigation::kScale;
  o.sigma_factor = 10.0;
  const std::vector<Judgement> j{judged(ChannelClass::kLos, 1.0), judged(ChannelClass::kNlos, 0.0),
                                 judged(ChannelClass::kNlos, 0.5)};
  mitigate(list, j, o);
  EXPECT_DOUBLE_EQ(list[0].weight, 1.0);
  EXPECT_DOUBLE_EQ(list[1].weight, 0.01);        // σ × 10
  EXPECT_DOUBLE_EQ(list[2].weight, 1.0 / 50.5);  // the mixture's variance: (0.5 + 0.5 · 100) σ²
}

TEST(Mitigation, ExcludeDropsTheLeastLikelyLosButKeepsEnough) {
  std::vector<RangeMeas> list(5);
  for (int i = 0; i < 5; ++i) list[static_cast<size_t>(i)].anchor = i;
  std::vector<Judgement> j(5, kLos);
  j[1] = judged(ChannelClass::kNlos, 0.3);
  j[3] = judged(ChannelClass::kMp, 0.1);
  MitigationOptions o;
  o.mode = Mitigation::kExclude;
  o.min_measurements = 4;
  const MitigationSummary s = mitigate(list, j, o);
  ASSERT_EQ(list.size(), 4u);  // only one may go: anchor 3, the less likely LOS
  EXPECT_EQ(s.excluded, 1);
  for (const auto& r : list) EXPECT_NE(r.anchor, 3);
  EXPECT_LT(list[1].weight, 1.0);  // anchor 1 stays, weighted as NLOS
  EXPECT_EQ(list[1].anchor, 1);
}

TEST(Mitigation, EachModeBringsTheFixBackFromABlockedRange) {
  const Room room;
  const double none = room.error(room.ranges);
  EXPECT_GT(none, 0.25);  // one range 1.2 m long pulls a 6-anchor fix by decimetres
  auto run = [&](Mitigation mode, const std::vector<Judgement>& j) {
    std::vector<RangeMeas> list = room.ranges;
    MitigationOptions o;
    o.mode = mode;
    mitigate(list, j, o);
    return room.error(list);
  };
  EXPECT_LT(run(Mitigation::kWeight, one_nlos()), 0.1 * none);
  EXPECT_LT(run(Mitigation::kScale, one_nlos()), 0.15 * none);  // σ × 9.5 against Algorithm 2's σ × 14
  EXPECT_LT(run(Mitigation::kExclude, one_nlos()), 1e-6);       // five exact ranges remain
  EXPECT_LT(run(Mitigation::kCorrect, one_nlos(1.2)), 1e-6);
  EXPECT_NEAR(run(Mitigation::kNone, one_nlos()), none, 1e-12);
}

TEST(Mitigation, TdoaLinksCombine) {
  const Judgement nlos = judged(ChannelClass::kNlos, 0.2, 0.5);
  const Judgement los = judged(ChannelClass::kLos, 0.9, 0.0);
  const Judgement ab = combine_tdoa(los, nlos);
  EXPECT_TRUE(ab.known);
  EXPECT_EQ(ab.cls, ChannelClass::kNlos);
  EXPECT_DOUBLE_EQ(ab.p[0], 0.18);
  EXPECT_DOUBLE_EQ(ab.bias, 0.5);  // a longer path to B lengthens |p − B| − |p − A|
  EXPECT_DOUBLE_EQ(combine_tdoa(nlos, los).bias, -0.5);
  EXPECT_EQ(combine_tdoa(los, los).cls, ChannelClass::kLos);
  EXPECT_FALSE(combine_tdoa(los, Judgement{}).known);
}

TEST(Mitigation, NamesRoundTrip) {
  for (const char* n : {"none", "weight", "scale", "exclude", "correct"}) {
    const auto m = mitigation_by_name(n);
    ASSERT_TRUE(m) << n;
    EXPECT_EQ(mitigation_name(*m), n);
  }
  EXPECT_FALSE(mitigation_by_name("drop"));
}

}  // namespace
}  // namespace rtls::nlos
