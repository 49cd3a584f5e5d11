#include "rtls/nlos/range_error.hpp"

#include <gtest/gtest.h>

#include <random>

#include "rtls/nlos/model_file.hpp"
#include "support/test_support.hpp"

namespace rtls::nlos {
namespace {

// A bias that depends on the power difference only (as a blocked path's does in the simulator):
// 0 below 6 dB, then 0.08 m per dB, with 2 cm of noise.
ErrorSet ramp(int n, uint64_t seed) {
  ErrorSet s;
  s.features = {Feature::kDist, Feature::kPowerDif};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> dist(1.0, 20.0), diff(0.0, 16.0);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (int i = 0; i < n; ++i) {
    const double d = dist(rng), p = diff(rng);
    s.x.push_back(d);
    s.x.push_back(p);
    s.y.push_back(std::max(0.0, 0.08 * (p - 6.0)) + noise(rng));
  }
  return s;
}

TEST(RangeError, LearnsTheBiasAndPredictsOneRowAsTheLibraryDoes) {
  TrainOptions o;
  o.rounds = 60;
  const auto model = train_range_error(ramp(2000, 1), o);
  EXPECT_NE(model->info().library.find("xgboost 1."), std::string::npos);
  const ErrorSet test = ramp(300, 2);
  const std::vector<double> batch = model->predict_batch(test);
  ASSERT_EQ(batch.size(), test.rows());
  double se = 0.0;
  for (size_t i = 0; i < test.rows(); ++i) {
    const double one = model->predict(test.row(i));  // the flat trees
    EXPECT_NEAR(one, batch[i], 1e-5 * (1.0 + std::abs(batch[i])));
    se += std::pow(one - test.y[i], 2);
  }
  EXPECT_LT(std::sqrt(se / static_cast<double>(test.rows())), 0.05);  // the noise is 0.02
  const double blocked[2] = {5.0, 14.0}, clear[2] = {5.0, 2.0};
  EXPECT_NEAR(model->predict(blocked), 0.64, 0.06);
  EXPECT_NEAR(model->predict(clear), 0.0, 0.04);
}

TEST(RangeError, ModelFilesRoundTripAndKeepToTheirKind) {
  TrainOptions o;
  o.rounds = 10;
  const auto model = train_range_error(ramp(300, 3), o);
  const auto path = rtls::test::scratch_dir("range_error_file") / "bias.json";
  save_range_error_model(*model, path, "ramp");
  const auto back = load_range_error_model(path);
  EXPECT_EQ(back->info().features, model->info().features);
  const double x[2] = {3.0, 11.0};
  EXPECT_EQ(back->predict(x), model->predict(x));
  // Neither kind of file loads as the other.
  EXPECT_THROW(load_model(path), std::runtime_error);
  LabelledSet s;
  s.features = {Feature::kPowerDiff};
  s.classes = 2;
  s.x = {1.0, 12.0};
  s.y = {ChannelClass::kLos, ChannelClass::kNlos};
  const auto classifier = train(ModelKind::kThreshold, s);
  try {
    range_error_model_from_json(model_to_json(*classifier), "c.json");
    ADD_FAILURE() << "a channel model loaded as a range-error model";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("c.json: not a range-error model"), std::string::npos) << e.what();
  }
  EXPECT_THROW(train_range_error(ErrorSet{}), std::invalid_argument);
  const double errors[] = {0.1, kNaN};
  ChannelReading a, b;
  a.snr = b.snr = 10.0;
  a.power_dif = b.power_dif = 3.0;
  const ChannelReading readings[] = {a, b};
  SetProblems problems;
  const ErrorSet made = make_error_set(readings, errors, util_features(), kDatasetPowerConstant, &problems);
  EXPECT_EQ(made.rows(), 1u);
  EXPECT_EQ(problems.skipped, 1);
  EXPECT_EQ(problems.first, "row 2: the error is missing");
}

}  // namespace
}  // namespace rtls::nlos
