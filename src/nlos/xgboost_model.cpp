// Multi-class soft probabilities (multi:softprob, also for 2 classes so that every model reports
// the same way), histogram trees grown leaf-wise: the settings LightGBM, the dissertation's library,
// uses by default (31 leaves, learning rate 0.1), 100 rounds. One thread, a fixed seed: the same
// data give the same model on any machine.
#include "xgboost_model.hpp"

#include <xgboost/c_api.h>
#include <xgboost/version_config.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "tree_ensemble.hpp"

namespace rtls::nlos::detail {
namespace {

void check(int rc, const char* what) {
  if (rc != 0) throw std::runtime_error(std::string("xgboost: ") + what + ": " + XGBGetLastError());
}

struct Booster {
  BoosterHandle h = nullptr;
  Booster() = default;
  Booster(const Booster&) = delete;
  Booster& operator=(const Booster&) = delete;
  ~Booster() {
    if (h != nullptr) XGBoosterFree(h);
  }
};

struct Matrix {
  DMatrixHandle h = nullptr;
  Matrix(const Matrix&) = delete;
  Matrix& operator=(const Matrix&) = delete;
  Matrix(const float* data, size_t rows, size_t cols) {  // NOLINT: the library copies the data
    check(XGDMatrixCreateFromMat(data, rows, cols, NAN, &h), "creating the training matrix");
  }
  ~Matrix() {
    if (h != nullptr) XGDMatrixFree(h);
  }
};

std::string xgboost_library_version() {
  return "xgboost " + std::to_string(XGBOOST_VER_MAJOR) + "." + std::to_string(XGBOOST_VER_MINOR) + "." +
         std::to_string(XGBOOST_VER_PATCH);
}

constexpr int kMaxFeatures = kFeatureCount;

std::string save_json(BoosterHandle h) {
  bst_ulong len = 0;
  const char* data = nullptr;
  check(XGBoosterSaveModelToBuffer(h, "{\"format\": \"json\"}", &len, &data), "saving the model");
  return std::string(data, len);
}

// In-place prediction from a dense float matrix; the array interface and the configuration are
// formatted into fixed buffers (no allocation on our side). Returns the library's result rows.
const float* predict_dense(BoosterHandle h, const float* x, size_t rows, size_t cols) {
  std::array<char, 160> values{};
  std::snprintf(values.data(), values.size(),
                "{\"data\": [%llu, true], \"shape\": [%zu, %zu], \"typestr\": \"<f4\", \"version\": 3}",
                static_cast<unsigned long long>(reinterpret_cast<uintptr_t>(x)), rows, cols);
  const char* config =
      "{\"type\": 0, \"training\": false, \"iteration_begin\": 0, \"iteration_end\": 0, \"strict_shape\": "
      "true, \"cache_id\": 0, \"missing\": NaN}";
  const bst_ulong* shape = nullptr;
  bst_ulong dim = 0;
  const float* result = nullptr;
  check(XGBoosterPredictFromDense(h, values.data(), config, nullptr, &shape, &dim, &result), "predicting");
  return result;
}

void set_param(BoosterHandle h, const char* name, const std::string& value) {
  check(XGBoosterSetParam(h, name, value.c_str()), name);
}

// Trees grown leaf-wise on histograms, as LightGBM does by default; one thread and a seed.
std::unique_ptr<Booster> boost(const float* x, const float* y, size_t rows, size_t cols,
                               const char* objective, int classes, const TrainOptions& o) {
  if (cols == 0 || cols > static_cast<size_t>(kMaxFeatures))
    throw std::invalid_argument("1 to " + std::to_string(kMaxFeatures) + " features");
  Matrix m(x, rows, cols);
  check(XGDMatrixSetFloatInfo(m.h, "label", y, rows), "setting the labels");
  auto b = std::make_unique<Booster>();
  check(XGBoosterCreate(&m.h, 1, &b->h), "creating the booster");
  set_param(b->h, "objective", objective);
  if (classes > 1) set_param(b->h, "num_class", std::to_string(classes));
  set_param(b->h, "tree_method", "hist");
  set_param(b->h, "grow_policy", "lossguide");
  set_param(b->h, "max_depth", "0");
  set_param(b->h, "max_leaves", std::to_string(o.max_leaves));
  set_param(b->h, "eta", std::to_string(o.learning_rate));
  set_param(b->h, "nthread", std::to_string(o.threads));
  set_param(b->h, "seed", std::to_string(o.seed));
  set_param(b->h, "verbosity", "0");
  for (int i = 0; i < o.rounds; ++i) {
    check(XGBoosterUpdateOneIter(b->h, i, m.h), "training");
    if (o.progress) o.progress(i + 1, o.rounds);
  }
  return b;
}

std::unique_ptr<Booster> load(std::string_view library_model, size_t features) {
  auto b = std::make_unique<Booster>();
  check(XGBoosterCreate(nullptr, 0, &b->h), "creating the booster");
  check(XGBoosterLoadModelFromBuffer(b->h, library_model.data(), library_model.size()), "loading the model");
  bst_ulong n = 0;
  check(XGBoosterGetNumFeature(b->h, &n), "reading the feature count");
  if (n != features)
    throw std::runtime_error("the xgboost model reads " + std::to_string(n) +
                             " features but its file lists " + std::to_string(features));
  set_param(b->h, "nthread", "1");
  return b;
}

class XgbModel final : public Classifier {
 public:
  XgbModel(ModelInfo info, std::unique_ptr<Booster> booster)
      : Classifier(std::move(info)), b_(std::move(booster)) {
    forest_ = TreeEnsemble::from_xgboost_json(library_model(), this->info().classes,
                                              static_cast<int>(this->info().features.size()));
  }

  // One measurement: the flat copy of the trees (no allocation, no library call).
  void probabilities(std::span<const double> f, ClassProbabilities& out) const override {
    std::array<float, kMaxFeatures> row{};
    const size_t n = info().features.size();
    for (size_t i = 0; i < n; ++i) row[i] = static_cast<float>(f[i]);
    forest_.probabilities(std::span<const float>(row.data(), n), out);
  }

  // A batch: one call into the library (tests hold the flat trees to it).
  void probabilities_batch(const LabelledSet& set, std::vector<ClassProbabilities>& out) const override {
    out.resize(set.rows());
    if (set.rows() == 0) return;
    const std::vector<float> x(set.x.begin(), set.x.end());
    predict(x.data(), set.rows(), out.data());
  }

  std::string library_model() const override { return save_json(b_->h); }

 private:
  void predict(const float* x, size_t rows, ClassProbabilities* out) const {
    const float* result = predict_dense(b_->h, x, rows, info().features.size());
    const int k = info().classes;
    for (size_t i = 0; i < rows; ++i) {
      out[i] = {};
      for (int c = 0; c < k; ++c) out[i][static_cast<size_t>(c)] = result[i * static_cast<size_t>(k) + c];
    }
  }

  std::unique_ptr<Booster> b_;
  TreeEnsemble forest_;
};

class XgbErrorModel final : public RangeErrorModel {
 public:
  XgbErrorModel(ModelInfo info, std::unique_ptr<Booster> booster)
      : info_(std::move(info)), b_(std::move(booster)) {
    forest_ = TreeEnsemble::from_xgboost_json(library_model(), 1, static_cast<int>(info_.features.size()));
  }
  const ModelInfo& info() const override { return info_; }
  double predict(std::span<const double> f) const override {
    std::array<float, kMaxFeatures> row{};
    const size_t n = info_.features.size();
    for (size_t i = 0; i < n; ++i) row[i] = static_cast<float>(f[i]);
    return forest_.value(std::span<const float>(row.data(), n));
  }
  std::vector<double> predict_batch(const ErrorSet& set) const override {
    if (set.rows() == 0) return {};
    const std::vector<float> x(set.x.begin(), set.x.end());
    const float* r = predict_dense(b_->h, x.data(), set.rows(), info_.features.size());
    return std::vector<double>(r, r + set.rows());
  }
  std::string library_model() const override { return save_json(b_->h); }

 private:
  ModelInfo info_;
  std::unique_ptr<Booster> b_;
  TreeEnsemble forest_;
};

}  // namespace

std::unique_ptr<RangeErrorModel> train_xgboost_error(const ErrorSet& set, const TrainOptions& o) {
  const std::vector<float> x(set.x.begin(), set.x.end()), y(set.y.begin(), set.y.end());
  auto b = boost(x.data(), y.data(), set.rows(), set.features.size(), "reg:squarederror", 1, o);
  ModelInfo info;
  info.kind = ModelKind::kXgboost;
  info.classes = 0;
  info.features = set.features;
  info.library = xgboost_library_version();
  return std::make_unique<XgbErrorModel>(std::move(info), std::move(b));
}

std::unique_ptr<RangeErrorModel> restore_xgboost_error(ModelInfo info, std::string_view library_model) {
  auto b = load(library_model, info.features.size());
  if (info.library != xgboost_library_version())
    info.library += " (loaded by " + xgboost_library_version() + ")";
  return std::make_unique<XgbErrorModel>(std::move(info), std::move(b));
}

std::unique_ptr<Classifier> train_xgboost(const LabelledSet& set, const TrainOptions& o) {
  std::vector<float> x(set.x.begin(), set.x.end()), y(set.rows());
  for (size_t i = 0; i < set.rows(); ++i) y[i] = static_cast<float>(set.y[i]);
  auto b = boost(x.data(), y.data(), set.rows(), set.features.size(), "multi:softprob", set.classes, o);
  ModelInfo info;
  info.kind = ModelKind::kXgboost;
  info.classes = set.classes;
  info.features = set.features;
  info.library = xgboost_library_version();
  return std::make_unique<XgbModel>(std::move(info), std::move(b));
}

std::unique_ptr<Classifier> restore_xgboost(ModelInfo info, std::string_view library_model) {
  auto b = load(library_model, info.features.size());
  if (info.library != xgboost_library_version())
    info.library += " (loaded by " + xgboost_library_version() + ")";
  return std::make_unique<XgbModel>(std::move(info), std::move(b));
}

}  // namespace rtls::nlos::detail
