#include "rtls/core/fix.hpp"

#include <gtest/gtest.h>

#include "rtls/core/anchor.hpp"

namespace rtls {
namespace {

TEST(Method, EveryNameRoundTrips) {
  for (auto name : method_names()) {
    auto m = method_from_name(name);
    ASSERT_TRUE(m.has_value()) << name;
    EXPECT_EQ(method_name(*m), name);
  }
  EXPECT_FALSE(method_from_name("simplex").has_value());
}

TEST(Flags, NamesRoundTripAndUnknownNamesAreRejected) {
  const uint32_t f = fix_flag::kAmbiguous | fix_flag::kFixedHeight | fix_flag::kOutliers;
  EXPECT_EQ(flags_to_string(f), "ambiguous|fixed_height|outliers");
  EXPECT_EQ(flags_from_string("ambiguous|fixed_height|outliers"), f);
  EXPECT_EQ(flags_from_string(""), 0u);
  EXPECT_EQ(flags_from_string("19"), 19u);
  EXPECT_FALSE(flags_from_string("ambiguous|bogus").has_value());
}

TEST(AnchorSet, DuplicateIdsAreRefusedAndLookupWorks) {
  AnchorSet set;
  EXPECT_EQ(set.add({"A", {1, 2, 3}, 0}), 0);
  EXPECT_EQ(set.add({"7", {0, 0, 0}, 0}), 1);
  EXPECT_FALSE(set.add({"A", {9, 9, 9}, 0}).has_value());
  EXPECT_EQ(set.size(), 2);
  EXPECT_EQ(set.find("7"), 1);
  EXPECT_FALSE(set.find("8").has_value());
  EXPECT_DOUBLE_EQ(set.position(0).y(), 2.0);
}

}  // namespace
}  // namespace rtls
