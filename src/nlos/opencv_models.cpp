// kForest: cv::ml::RTrees with the dissertation's 50 trees, √d features tried per split, grown
// until a node holds fewer than 2 samples (scikit-learn's defaults, which the dissertation used);
// probabilities are the trees' votes. kBayes: cv::ml::NormalBayesClassifier on standardised
// features. It is a Gaussian per class with a full covariance, so it is not "naive"; OpenCV has no
// diagonal version. The dissertation's GaussianNB is the diagonal special case of it. kMlp:
// cv::ml::ANN_MLP with the dissertation's three hidden layers of 128 on standardised features.
// OpenCV offers one activation for every layer and no Adam, so it is the symmetric sigmoid,
// trained by RPROP on the whole set against ±1 targets (one output per class); the class
// probabilities are a softmax of the outputs, a score rather than a calibrated probability.
#include "opencv_models.hpp"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/core/version.hpp>
#include <opencv2/ml.hpp>
#include <stdexcept>
#include <string>

namespace rtls::nlos::detail {
namespace {

std::string opencv_library_version() { return std::string("opencv ") + CV_VERSION; }

// Rows of the set as a CV_32F matrix, standardised if the scaling is not empty.
cv::Mat samples(std::span<const double> x, size_t rows, const Scaling& s) {
  const size_t d = x.size() / std::max<size_t>(rows, 1);
  cv::Mat m(static_cast<int>(rows), static_cast<int>(d), CV_32F);
  for (size_t i = 0; i < rows; ++i)
    for (size_t j = 0; j < d; ++j) {
      const double v = x[i * d + j];
      m.at<float>(static_cast<int>(i), static_cast<int>(j)) = static_cast<float>(s.apply(j, v));
    }
  return m;
}

class OpenCvModel final : public Classifier {
 public:
  OpenCvModel(ModelInfo info, cv::Ptr<cv::ml::StatModel> m) : Classifier(std::move(info)), m_(std::move(m)) {}

  void probabilities(std::span<const double> f, ClassProbabilities& out) const override {
    predict(samples(f, 1, info().scaling), &out);
  }
  void probabilities_batch(const LabelledSet& set, std::vector<ClassProbabilities>& out) const override {
    out.resize(set.rows());
    if (!out.empty()) predict(samples(set.x, set.rows(), info().scaling), out.data());
  }
  std::string library_model() const override {
    cv::FileStorage fs(".json",
                       cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_JSON);
    fs << m_->getDefaultName() << "{";  // as StatModel::save writes it, so that loadFromString finds it
    m_->write(fs);
    fs << "}";
    return fs.releaseAndGetString();
  }

 private:
  void predict(const cv::Mat& x, ClassProbabilities* out) const {
    const int k = info().classes;
    if (info().kind == ModelKind::kForest) {
      cv::Mat votes;
      m_.dynamicCast<cv::ml::RTrees>()->getVotes(x, votes, 0);  // row 0: class labels, then counts
      for (int i = 0; i < x.rows; ++i) {
        out[i] = {};
        double total = 0.0;
        for (int c = 0; c < votes.cols; ++c) total += votes.at<int>(i + 1, c);
        for (int c = 0; c < votes.cols; ++c) {
          const int label = votes.at<int>(0, c);
          if (label >= 0 && label < k && total > 0)
            out[i][static_cast<size_t>(label)] = votes.at<int>(i + 1, c) / total;
        }
      }
      return;
    }
    if (info().kind == ModelKind::kMlp) {
      cv::Mat outputs;
      m_->predict(x, outputs);
      for (int i = 0; i < x.rows; ++i) {
        out[i] = {};
        float top = outputs.at<float>(i, 0);
        for (int c = 1; c < k; ++c) top = std::max(top, outputs.at<float>(i, c));
        double total = 0.0;
        for (int c = 0; c < k; ++c)
          total += out[i][static_cast<size_t>(c)] = std::exp(outputs.at<float>(i, c) - top);
        for (int c = 0; c < k; ++c) out[i][static_cast<size_t>(c)] /= total;
      }
      return;
    }
    cv::Mat labels, probs;
    m_.dynamicCast<cv::ml::NormalBayesClassifier>()->predictProb(x, labels, probs);
    for (int i = 0; i < x.rows; ++i) {
      out[i] = {};
      double total = 0.0;
      for (int c = 0; c < k; ++c) total += probs.at<float>(i, c);
      for (int c = 0; c < k; ++c)
        out[i][static_cast<size_t>(c)] = total > 0 ? probs.at<float>(i, c) / total : 1.0 / k;
    }
  }

  cv::Ptr<cv::ml::StatModel> m_;
};

}  // namespace

std::unique_ptr<Classifier> train_opencv(ModelKind kind, const LabelledSet& set, const TrainOptions& o) {
  ModelInfo info;
  info.kind = kind;
  info.classes = set.classes;
  info.features = set.features;
  info.library = opencv_library_version();
  if (kind != ModelKind::kForest) info.scaling = fit_scaling(set);
  cv::Mat responses;
  if (kind == ModelKind::kMlp) {  // one output per class: +1 for its class, −1 for the others
    responses = cv::Mat(static_cast<int>(set.rows()), set.classes, CV_32F, cv::Scalar(-1.0f));
    for (size_t i = 0; i < set.rows(); ++i)
      responses.at<float>(static_cast<int>(i), static_cast<int>(set.y[i])) = 1.0f;
  } else {
    responses = cv::Mat(static_cast<int>(set.rows()), 1, CV_32S);
    for (size_t i = 0; i < set.rows(); ++i)
      responses.at<int>(static_cast<int>(i)) = static_cast<int>(set.y[i]);
  }
  const auto data =
      cv::ml::TrainData::create(samples(set.x, set.rows(), info.scaling), cv::ml::ROW_SAMPLE, responses);
  cv::theRNG().state = o.seed;
  cv::Ptr<cv::ml::StatModel> m;
  if (kind == ModelKind::kForest) {
    auto rf = cv::ml::RTrees::create();
    rf->setMaxDepth(64);
    rf->setMinSampleCount(2);
    rf->setActiveVarCount(0);  // √d
    rf->setUseSurrogates(false);
    rf->setCVFolds(0);
    rf->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, o.forest_trees, 0.0));
    m = rf;
  } else if (kind == ModelKind::kMlp) {
    auto mlp = cv::ml::ANN_MLP::create();
    std::vector<int> layers{static_cast<int>(set.features.size())};
    layers.insert(layers.end(), o.mlp_hidden.begin(), o.mlp_hidden.end());
    layers.push_back(set.classes);
    mlp->setLayerSizes(layers);
    mlp->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 1.0, 1.0);
    mlp->setTrainMethod(cv::ml::ANN_MLP::RPROP);
    mlp->setTermCriteria(
        cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, o.mlp_epochs, 1e-6));
    m = mlp;
  } else {
    m = cv::ml::NormalBayesClassifier::create();
  }
  if (o.progress) o.progress(0, 1);
  try {
    if (!m->train(data)) throw std::runtime_error("training failed");
  } catch (const cv::Exception& e) {
    throw std::runtime_error(std::string("opencv: ") + e.what());
  }
  if (o.progress) o.progress(1, 1);
  return std::make_unique<OpenCvModel>(std::move(info), std::move(m));
}

std::unique_ptr<Classifier> restore_opencv(ModelInfo info, std::string_view library_model) {
  if (info.kind != ModelKind::kForest && info.scaling.empty())
    throw std::runtime_error(std::string("a ") + (info.kind == ModelKind::kMlp ? "MLP" : "normal Bayes") +
                             " model needs its scaling");
  cv::Ptr<cv::ml::StatModel> m;
  try {
    const std::string text(library_model);
    if (info.kind == ModelKind::kForest)
      m = cv::Algorithm::loadFromString<cv::ml::RTrees>(text);
    else if (info.kind == ModelKind::kMlp)
      m = cv::Algorithm::loadFromString<cv::ml::ANN_MLP>(text);
    else
      m = cv::Algorithm::loadFromString<cv::ml::NormalBayesClassifier>(text);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(std::string("opencv: ") + e.what());
  }
  if (m.empty() || !m->isTrained()) throw std::runtime_error("opencv: the model text holds no trained model");
  if (m->getVarCount() != static_cast<int>(info.features.size()))
    throw std::runtime_error("the opencv model reads " + std::to_string(m->getVarCount()) +
                             " features but its file lists " + std::to_string(info.features.size()));
  if (info.library != opencv_library_version())
    info.library += " (loaded by " + opencv_library_version() + ")";
  return std::make_unique<OpenCvModel>(std::move(info), std::move(m));
}

}  // namespace rtls::nlos::detail
