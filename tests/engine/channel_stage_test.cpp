// The channel stage on hand-made diagnostics and the power-threshold model: which records it finds,
// how a TDOA takes the class of its two links, and what it counts.
#include "rtls/engine/channel_stage.hpp"

#include <gtest/gtest.h>

#include "support/nlos_fixtures.hpp"

namespace rtls::engine {
namespace {

// A logged reception with the registers of test::link_registers.
RxDiagnostics reading(const std::string& tag, double t, const std::string& anchor, bool los) {
  const LinkDiagnostics l = test::link_registers(-1, los);
  RxDiagnostics d;
  d.t = t;
  d.tag = tag;
  d.anchor = anchor;
  d.fp_ampl1 = l.fp_ampl1;
  d.fp_ampl2 = l.fp_ampl2;
  d.fp_ampl3 = l.fp_ampl3;
  d.cir_power = l.cir_power;
  d.rxpacc = l.rxpacc;
  d.std_noise = l.std_noise;
  return d;
}

std::unique_ptr<nlos::Classifier> threshold() { return test::threshold_model(); }

AnchorSet four() {
  AnchorSet a;
  for (const char* id : {"A0", "A1", "A2", "A3"}) a.add({id, Vec3::Zero()});
  return a;
}

TEST(ChannelStage, TdoasTakeTheClassOfBothLinksAndMissingRecordsAreCounted) {
  const AnchorSet anchors = four();
  ChannelStage stage(threshold(), {}, anchors);
  EXPECT_TRUE(stage.add(reading("T", 1.0, "A0", true)));
  EXPECT_TRUE(stage.add(reading("T", 1.0, "A1", true)));
  EXPECT_TRUE(stage.add(reading("T", 1.0, "A2", false)));  // blocked
  EXPECT_TRUE(stage.add(reading("T", 1.0, "A3", true)));
  EXPECT_FALSE(stage.add(reading("T", 1.0, "B9", true)));  // not an anchor of the site
  Epoch e;
  e.tag = "T";
  e.t = 1.0;
  for (int b = 1; b < 4; ++b) {
    TdoaMeas m;
    m.anchor_a = 0;
    m.anchor_b = b;
    e.tdoas.push_back(m);
  }
  const nlos::MitigationSummary s = stage.apply(e);
  EXPECT_EQ(s.judged, 3);
  EXPECT_EQ(s.nlos, 1);
  EXPECT_EQ(s.down_weighted, 1);
  EXPECT_EQ(e.tdoas[0].weight, 1.0);
  EXPECT_LT(e.tdoas[1].weight, 0.1);  // A0–A2 goes through the blocked link
  EXPECT_EQ(e.tdoas[2].weight, 1.0);

  // No records at this time: left alone, and counted once per link (the reference A0 is in all three
  // pairs but is one link).
  Epoch later = e;
  later.t = 2.0;
  for (auto& m : later.tdoas) m.weight = 1.0;
  const nlos::MitigationSummary none = stage.apply(later);
  EXPECT_EQ(none.judged, 0);
  for (const auto& m : later.tdoas) EXPECT_EQ(m.weight, 1.0);
  EXPECT_EQ(stage.totals().epochs, 2u);
  EXPECT_EQ(stage.totals().epochs_mitigated, 1u);
  EXPECT_EQ(stage.last_without_diagnostics(), 4);
  EXPECT_EQ(stage.totals().without_diagnostics, 4u);
  EXPECT_NE(stage.totals().summary().find("4 without diagnostics"), std::string::npos)
      << stage.totals().summary();
}

TEST(ChannelStage, AReadingTheModelCannotUseIsNamedAndLeftAlone) {
  const AnchorSet anchors = four();
  ChannelStage stage(threshold(), {}, anchors);
  RxDiagnostics broken = reading("T", 0.5, "A1", true);
  broken.rxpacc = kNaN;
  stage.add(broken);
  Epoch e;
  e.tag = "T";
  e.t = 0.5;
  RangeMeas r;
  r.anchor = 1;
  r.range = 3.0;
  e.ranges.push_back(r);
  stage.apply(e);
  EXPECT_EQ(e.ranges[0].weight, 1.0);
  EXPECT_EQ(stage.totals().unreadable, 1u);
  EXPECT_EQ(stage.totals().first_unreadable, "tag T anchor A1 t=0.5: feature rxpacc is missing");
}

}  // namespace
}  // namespace rtls::engine
