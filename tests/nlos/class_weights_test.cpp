#include "rtls/nlos/class_weights.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace rtls::nlos {
namespace {

std::vector<ChannelClass> classes_of(const std::string& s) {
  std::vector<ChannelClass> out;
  for (char c : s)
    out.push_back(c == 'L' ? ChannelClass::kLos : c == 'N' ? ChannelClass::kNlos : ChannelClass::kMp);
  return out;
}

std::vector<double> weights_of(const std::string& s, const ClassWeighting& w = {}) {
  const auto c = classes_of(s);
  std::vector<double> out(c.size());
  class_weights(c, out, w);
  return out;
}

// nlos-identification.md §5.4: the exact fractions of Algorithms 1 and 2.
TEST(ClassWeights, TheWorkedWeightVectors) {
  struct Row {
    const char* classes;
    double los, nlos, mp;
  };
  const Row rows[] = {
      {"LLLN", 31.0 / 96, 1.0 / 32, 0},
      {"LLNN", 15.0 / 32, 1.0 / 32, 0},
      {"LLLM", 5.0 / 16, 0, 1.0 / 16},
      {"LLNM", 29.0 / 64, 1.0 / 32, 1.0 / 16},
      {"LNNN", 29.0 / 32, 1.0 / 32, 0},
      {"LLLLN", 49.0 / 200, 1.0 / 50, 0},
      {"LLLNN", 8.0 / 25, 1.0 / 50, 0},
      {"LLLLLN", 71.0 / 360, 1.0 / 72, 0},
      {"LLLNMM", 67.0 / 216, 1.0 / 72, 1.0 / 36},
      {"LLLLLLLN", 127.0 / 896, 1.0 / 128, 0},
  };
  for (const Row& r : rows) {
    const std::string s = r.classes;
    const auto w = weights_of(s);
    double trace = 0.0;
    for (size_t i = 0; i < s.size(); ++i) {
      const double expected = s[i] == 'L' ? r.los : s[i] == 'N' ? r.nlos : r.mp;
      EXPECT_NEAR(w[i], expected, 1e-15) << s << " #" << i;
      trace += w[i];
    }
    EXPECT_NEAR(trace, 1.0, 1e-14) << s;
  }
}

TEST(ClassWeights, AllLosIsTheIdentityAndNoLosNeverDividesByZero) {
  for (double w : weights_of("LLLL")) EXPECT_EQ(w, 1.0);
  for (double w : weights_of("NNNN")) EXPECT_DOUBLE_EQ(w, 1.0 / 32);
  const auto w = weights_of("NNMM");
  EXPECT_DOUBLE_EQ(w[0], 1.0 / 32);
  EXPECT_DOUBLE_EQ(w[1], 1.0 / 32);
  EXPECT_DOUBLE_EQ(w[2], 1.0 / 16);
  EXPECT_DOUBLE_EQ(w[3], 1.0 / 16);
  EXPECT_TRUE(weights_of("").empty());
}

TEST(ClassWeights, TraceIsOneForAnyMixAndAnyFactors) {
  std::mt19937 rng(7);
  const ClassWeighting settings[] = {{}, {1.0 / 3.0, 0.5}, {1.0, 1.0}, {0.1, 2.0}};
  for (const ClassWeighting& cw : settings)
    for (int r = 2; r <= 32; ++r)
      for (int trial = 0; trial < 20; ++trial) {
        std::string s(static_cast<size_t>(r), 'L');
        std::uniform_int_distribution<int> k(0, 2);
        for (char& c : s) c = "LNM"[k(rng)];
        s[0] = 'L';
        if (s.find_first_not_of('L') == std::string::npos) s[1] = 'N';
        double trace = 0.0;
        for (double w : weights_of(s, cw)) {
          EXPECT_GT(w, 0.0);
          trace += w;
        }
        EXPECT_NEAR(trace, 1.0, 1e-13) << s;
      }
}

}  // namespace
}  // namespace rtls::nlos
