// kSvm: libsvm's C-SVC with an RBF kernel on standardised features, C = 1 and γ = 1/d, which is
// scikit-learn's SVC(gamma="scale") after standardisation (the dissertation's set-up; scikit-learn
// itself wraps libsvm). Probabilities are libsvm's: Platt sigmoids fitted by an internal 5-fold
// cross-validation and coupled pairwise, so training costs about six fits. libsvm prediction
// allocates per call; the allocation-free live model is xgb.
#include "svm_model.hpp"

#include <libsvm/svm.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace rtls::nlos::detail {
namespace {

std::string svm_library_version() {
  return "libsvm " + std::to_string(LIBSVM_VERSION / 100) + "." + std::to_string(LIBSVM_VERSION % 100);
}

void quiet(const char*) {}

struct ModelDeleter {
  void operator()(svm_model* m) const { svm_free_and_destroy_model(&m); }
};
using ModelPtr = std::unique_ptr<svm_model, ModelDeleter>;

// libsvm reads and writes models through files only: a private temporary file per call.
class TempFile {
 public:
  TempFile() {
    std::string pattern = (std::filesystem::temp_directory_path() / "rtls-svm-XXXXXX").string();
    const int fd = mkstemp(pattern.data());
    if (fd < 0) throw std::runtime_error("libsvm: cannot create a temporary file in " + pattern);
    close(fd);
    path_ = pattern;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const char* c_str() const { return path_.c_str(); }

 private:
  std::string path_;
};

std::string save_text(const svm_model& m) {
  TempFile f;
  if (svm_save_model(f.c_str(), &m) != 0) throw std::runtime_error("libsvm: cannot save the model");
  std::ifstream in(f.c_str(), std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

ModelPtr load_text(std::string_view text) {
  TempFile f;
  {
    std::ofstream out(f.c_str(), std::ios::binary);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out) throw std::runtime_error("libsvm: cannot write a temporary model file");
  }
  ModelPtr m(svm_load_model(f.c_str()));
  if (!m) throw std::runtime_error("libsvm: the model text is not a libsvm model");
  return m;
}

class SvmModel final : public Classifier {
 public:
  SvmModel(ModelInfo info, ModelPtr m, std::string text)
      : Classifier(std::move(info)), m_(std::move(m)), text_(std::move(text)) {
    svm_get_labels(m_.get(), labels_);
  }

  void probabilities(std::span<const double> f, ClassProbabilities& out) const override {
    svm_node x[kFeatureCount + 1];  // no heap here; libsvm's own call allocates
    const size_t d = f.size();
    for (size_t j = 0; j < d; ++j) x[j] = {static_cast<int>(j + 1), info().scaling.apply(j, f[j])};
    x[d] = {-1, 0.0};
    double p[kMaxClasses] = {};
    svm_predict_probability(m_.get(), x, p);
    out = {};
    for (int c = 0; c < svm_get_nr_class(m_.get()); ++c)
      if (labels_[c] >= 0 && labels_[c] < info().classes) out[static_cast<size_t>(labels_[c])] = p[c];
  }
  std::string library_model() const override { return text_; }

 private:
  ModelPtr m_;
  std::string text_;
  int labels_[kMaxClasses] = {0, 1, 2};
};

void check(const ModelInfo& info, const svm_model* m) {
  if (info.features.size() > static_cast<size_t>(kFeatureCount))
    throw std::runtime_error("an SVM model reads at most " + std::to_string(kFeatureCount) + " features");
  if (svm_check_probability_model(m) == 0)
    throw std::runtime_error("the libsvm model has no probability estimates");
  const int k = svm_get_nr_class(m);
  if (k < 2 || k > info.classes)
    throw std::runtime_error("the libsvm model has " + std::to_string(k) + " classes, not 2 to " +
                             std::to_string(info.classes));
  int highest = 0;  // libsvm stores no feature count: its support vectors show the highest index read
  for (int i = 0; i < m->l; ++i)
    for (const svm_node* x = m->SV[i]; x->index != -1; ++x) highest = std::max(highest, x->index);
  if (highest > static_cast<int>(info.features.size()))
    throw std::runtime_error("the libsvm model reads " + std::to_string(highest) +
                             " features but its file lists " + std::to_string(info.features.size()));
}

}  // namespace

std::unique_ptr<Classifier> train_svm(const LabelledSet& set, const TrainOptions& o) {
  ModelInfo info;
  info.kind = ModelKind::kSvm;
  info.classes = set.classes;
  info.features = set.features;
  info.library = svm_library_version();
  info.scaling = fit_scaling(set);
  const size_t d = set.features.size(), n = set.rows();
  std::vector<svm_node> nodes(n * (d + 1));
  std::vector<svm_node*> rows(n);
  std::vector<double> y(n);
  for (size_t i = 0; i < n; ++i) {
    svm_node* r = &nodes[i * (d + 1)];
    for (size_t j = 0; j < d; ++j) r[j] = {static_cast<int>(j + 1), info.scaling.apply(j, set.x[i * d + j])};
    r[d] = {-1, 0.0};
    rows[i] = r;
    y[i] = static_cast<double>(set.y[i]);
  }
  if (std::all_of(set.y.begin(), set.y.end(), [&](ChannelClass c) { return c == set.y[0]; }))
    throw std::invalid_argument("an SVM needs at least two classes in its training rows");
  svm_problem problem{static_cast<int>(n), y.data(), rows.data()};
  svm_parameter p{};
  p.svm_type = C_SVC;
  p.kernel_type = RBF;
  p.gamma = o.svm_gamma > 0.0 ? o.svm_gamma : 1.0 / static_cast<double>(d);
  p.C = o.svm_c;
  p.cache_size = 200;  // MB, scikit-learn's default
  p.eps = 1e-3;
  p.shrinking = 1;
  p.probability = 1;
  if (const char* error = svm_check_parameter(&problem, &p))
    throw std::invalid_argument(std::string("libsvm: ") + error);
  svm_set_print_string_function(quiet);
  std::srand(static_cast<unsigned>(o.seed));  // libsvm shuffles its probability folds with rand()
  if (o.progress) o.progress(0, 1);
  // The trained model points into `nodes`; its saved text owns its support vectors, so the
  // classifier keeps the reloaded copy and the training rows can go.
  ModelPtr trained(svm_train(&problem, &p));
  std::string text = save_text(*trained);
  trained.reset();
  ModelPtr m = load_text(text);
  check(info, m.get());
  if (o.progress) o.progress(1, 1);
  return std::make_unique<SvmModel>(std::move(info), std::move(m), std::move(text));
}

std::unique_ptr<Classifier> restore_svm(ModelInfo info, std::string_view library_model) {
  if (info.scaling.empty()) throw std::runtime_error("an SVM model needs its scaling");
  ModelPtr m = load_text(library_model);
  check(info, m.get());
  if (info.library != svm_library_version()) info.library += " (loaded by " + svm_library_version() + ")";
  return std::make_unique<SvmModel>(std::move(info), std::move(m), std::string(library_model));
}

}  // namespace rtls::nlos::detail
