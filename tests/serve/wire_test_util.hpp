// Shared pieces of the wire tests: a small site and a sink that keeps copies of what it receives.
#pragma once

#include <vector>

#include "rtls/serve/wire.hpp"

namespace rtls::test {

inline AnchorSet wire_site() {
  return AnchorSet(
      {{"A1", Vec3(0, 0, 2)}, {"A2", Vec3(10, 0, 2)}, {"A3", Vec3(10, 8, 2)}, {"7", Vec3(0, 8, 3)}});
}

struct Collected {
  std::vector<serve::WireMessage> messages;
  static void sink(void* context, serve::WireMessage& m) {
    static_cast<Collected*>(context)->messages.push_back(m);
  }
};

/// An epoch whose values are all exact in float32, so that it survives the binary format unchanged.
inline Epoch exact_epoch() {
  Epoch e;
  e.t = 1765670400.25;  // binary keeps t as float64
  e.tag = "FF1";
  e.ranges = {{0, 4.25, 0.0625}, {1, 7.5, 0.125}, {3, 3.0, 0.0}};
  e.tdoas = {{0, 2, -1.75, 0.03125}};
  e.aoas = {{2, -0.5, 1.25, 0.015625}};
  return e;
}

inline void expect_same(const Epoch& a, const Epoch& b) {
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.tag, b.tag);
  ASSERT_EQ(a.ranges.size(), b.ranges.size());
  ASSERT_EQ(a.tdoas.size(), b.tdoas.size());
  ASSERT_EQ(a.aoas.size(), b.aoas.size());
  for (size_t i = 0; i < a.ranges.size(); ++i) {
    EXPECT_EQ(a.ranges[i].anchor, b.ranges[i].anchor);
    EXPECT_EQ(a.ranges[i].range, b.ranges[i].range);
    EXPECT_EQ(a.ranges[i].sigma, b.ranges[i].sigma);
  }
  for (size_t i = 0; i < a.tdoas.size(); ++i) {
    EXPECT_EQ(a.tdoas[i].anchor_a, b.tdoas[i].anchor_a);
    EXPECT_EQ(a.tdoas[i].anchor_b, b.tdoas[i].anchor_b);
    EXPECT_EQ(a.tdoas[i].ddiff, b.tdoas[i].ddiff);
    EXPECT_EQ(a.tdoas[i].sigma, b.tdoas[i].sigma);
  }
  for (size_t i = 0; i < a.aoas.size(); ++i) {
    EXPECT_EQ(a.aoas[i].sensor, b.aoas[i].sensor);
    EXPECT_EQ(a.aoas[i].azimuth, b.aoas[i].azimuth);
    EXPECT_EQ(a.aoas[i].elevation, b.aoas[i].elevation);
    EXPECT_EQ(a.aoas[i].sigma, b.aoas[i].sigma);
  }
}

}  // namespace rtls::test
