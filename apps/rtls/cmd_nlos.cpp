// rtls nlos: channel classifiers (LOS / NLOS / multipath) from DW1000 diagnostics — train a model,
// score it (on a labelled file, or by k-fold cross-validation), classify a file. docs/nlos.md.
#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "nlos_error.hpp"
#include "rtls/io/channel_table_io.hpp"
#include "rtls/io/util_static_io.hpp"
#include "rtls/nlos/cross_validation.hpp"
#include "rtls/nlos/model_file.hpp"

namespace rtls::cli {
namespace {

using nlos::ChannelClass;

struct NlosArgs {
  std::string data, model, out, features = "all", folds, write_folds, kind = "xgb", scheme = "stratified";
  std::string target = "class";
  int classes = 3, cv = 0, rounds = 100;
  uint64_t seed = 1;
  bool json = false, quiet = false, anchor_links = false;
};

struct Table {
  std::vector<nlos::ChannelReading> readings;
  std::vector<ChannelClass> labels;
  std::vector<io::ChannelRow> rows;
};

Table read_table(const std::string& path, bool need_labels) {
  io::Diagnostics diag = make_diagnostics(false);
  Table t;
  t.rows = io::read_channel_table(path, diag);
  for (const auto& r : t.rows) {
    if (need_labels && !r.label)
      throw std::runtime_error(path + ": no Label or class column to train or score on");
    t.readings.push_back(r.reading);
    t.labels.push_back(r.label.value_or(ChannelClass::kLos));
  }
  if (diag.errors() > 0) std::cerr << "rtls nlos: " << path << ": " << diag.summary() << "\n";
  if (t.rows.empty()) throw std::runtime_error(path + ": no usable rows");
  return t;
}

nlos::LabelledSet make_labelled(const Table& t, const nlos::FeatureList& features, int classes, double a,
                                const std::string& path) {
  nlos::SetProblems problems;
  auto set = nlos::make_set(t.readings, t.labels, features, classes, a, &problems);
  if (problems.skipped > 0)
    std::cerr << fmt::format("rtls nlos: {}: {} rows without the model's features skipped (first: {})\n",
                             path, problems.skipped, problems.first);
  if (set.rows() == 0) throw std::runtime_error(path + ": no row has every feature the model needs");
  return set;
}

nlos::TrainOptions train_options(const NlosArgs& a) {
  nlos::TrainOptions o;
  o.rounds = a.rounds;
  o.seed = a.seed;
  if (!a.quiet)
    o.progress = [bar = progress_printer("  training ")](int done, int total) {
      bar(total > 0 ? static_cast<double>(done) / total : 1.0);
    };
  return o;
}

nlos::ModelKind kind_of(const std::string& name) {
  const auto k = nlos::model_kind_by_name(name);
  if (!k) throw std::runtime_error("--model must be xgb, svm, rf, nb, mlp or threshold, not '" + name + "'");
  return *k;
}

nlos::FeatureList features_for(nlos::ModelKind kind, const std::string& list) {
  if (kind == nlos::ModelKind::kThreshold) return {nlos::Feature::kPowerDiff};
  try {
    return nlos::parse_feature_list(list);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--features: ") + e.what());
  }
}

void print_scores(const nlos::Confusion& m, double auc, const std::vector<double>& folds,
                  const std::string& what, bool json) {
  const int k = m.classes();
  if (json) {
    nlohmann::json j;
    j["what"] = what;
    j["rows"] = m.total();
    j["accuracy"] = m.accuracy();
    j["macro_f1"] = m.macro_f1();
    if (std::isfinite(auc)) j["roc_auc"] = auc;
    for (int c = 0; c < k; ++c) {
      const auto cls = static_cast<ChannelClass>(c);
      const auto s = m.scores(cls);
      j["classes"][std::string(nlos::class_name(cls))] = {
          {"precision", s.precision}, {"recall", s.recall}, {"f1", s.f1}, {"support", s.support}};
      for (int p = 0; p < k; ++p)
        j["confusion"][static_cast<size_t>(c)][static_cast<size_t>(p)] =
            m.at(cls, static_cast<ChannelClass>(p));
    }
    if (!folds.empty()) j["fold_accuracy"] = folds;
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << fmt::format("{}: {} rows\naccuracy {:.4f}  macro-F1 {:.4f}", what, m.total(), m.accuracy(),
                           m.macro_f1());
  if (std::isfinite(auc)) std::cout << fmt::format("  ROC AUC {:.4f}", auc);
  std::cout << "\n";
  if (!folds.empty()) {
    std::cout << "fold accuracy";
    for (double f : folds) std::cout << fmt::format(" {:.4f}", f);
    std::cout << "\n";
  }
  std::cout << "class  precision  recall  F1      support   confusion (predicted";
  for (int p = 0; p < k; ++p) std::cout << ' ' << nlos::class_name(static_cast<ChannelClass>(p));
  std::cout << ")\n";
  for (int c = 0; c < k; ++c) {
    const auto cls = static_cast<ChannelClass>(c);
    const auto s = m.scores(cls);
    std::cout << fmt::format("{:<6} {:9.4f} {:7.4f} {:7.4f} {:8d}  ", nlos::class_name(cls), s.precision,
                             s.recall, s.f1, s.support);
    for (int p = 0; p < k; ++p) std::cout << fmt::format(" {:6d}", m.at(cls, static_cast<ChannelClass>(p)));
    std::cout << "\n";
  }
}

std::vector<int> read_folds(const std::string& path, size_t rows) {
  io::Diagnostics diag = make_diagnostics(false);
  std::ifstream in = io::open_input(path, diag);
  io::CsvReader reader(in, path, diag);
  const int c = reader.require("fold");
  std::vector<int> folds;
  while (reader.next()) {
    io::RowParser row(reader);
    const double f = row.number(c, "fold");
    if (row.ok() && (f < 0 || f > 1000 || f != std::floor(f)))
      row.fail(io::IssueKind::kInvalidValue, "fold must be 0…1000");
    if (!row.accept()) throw std::runtime_error(path + ": a bad fold makes the folds meaningless");
    folds.push_back(static_cast<int>(f));
  }
  if (folds.size() != rows)
    throw std::runtime_error(fmt::format("{}: {} folds for {} rows", path, folds.size(), rows));
  return folds;
}

int run_train(const NlosArgs& a) {
  if (a.target == "error") {
    if (a.kind != "xgb") throw std::runtime_error("--target error trains xgb regression trees only");
    return train_range_error_model(a.data, a.features, a.out, train_options(a), a.quiet);
  }
  if (a.target != "class")
    throw std::runtime_error("--target must be class or error, not '" + a.target + "'");
  const auto kind = kind_of(a.kind);
  const Table t = read_table(a.data, true);
  const auto set =
      make_labelled(t, features_for(kind, a.features), a.classes, nlos::kDatasetPowerConstant, a.data);
  const auto model = nlos::train(kind, set, train_options(a));
  nlos::save_model(*model, a.out, fmt::format("{} ({} rows)", a.data, set.rows()));
  if (!a.quiet)
    std::cerr << fmt::format("rtls nlos: {} model ({} classes, features {}) written to {}\n", a.kind,
                             a.classes, nlos::format_feature_list(set.features), a.out);
  return 0;
}

int run_eval(const NlosArgs& a) {
  if (!a.model.empty() && is_range_error_model(a.model))
    return eval_range_error_model(a.data, a.model, a.json);
  const Table t = read_table(a.data, true);
  if (!a.model.empty()) {
    const auto model = nlos::load_model(a.model);
    const auto& info = model->info();
    const auto set = make_labelled(t, info.features, info.classes, info.power_constant, a.data);
    std::vector<nlos::ClassProbabilities> p;
    model->probabilities_batch(set, p);
    nlos::Confusion m(info.classes);
    for (size_t i = 0; i < set.rows(); ++i) m.add(set.y[i], nlos::most_probable(p[i], info.classes));
    print_scores(m, std::nan(""), {}, a.model + " on " + a.data, a.json);
    return 0;
  }
  if (a.cv < 2) throw std::runtime_error("rtls nlos eval needs --model MODEL or --cv K (K >= 2)");
  const auto kind = kind_of(a.kind);
  const auto set =
      make_labelled(t, features_for(kind, a.features), a.classes, nlos::kDatasetPowerConstant, a.data);
  const auto scheme = nlos::fold_scheme_by_name(a.scheme);
  if (!scheme) throw std::runtime_error("--scheme must be stratified or blocks");
  const auto folds =
      a.folds.empty() ? nlos::assign_folds(set.y, a.cv, *scheme, a.seed) : read_folds(a.folds, set.rows());
  if (!a.write_folds.empty()) {
    Output out(a.write_folds);
    out.stream() << "fold\n";
    for (int f : folds) out.stream() << f << "\n";
  }
  const auto cv = nlos::cross_validate(kind, set, folds, train_options(a), [&](int f, int k) {
    if (!a.quiet) std::cerr << fmt::format("fold {}/{}\n", f + 1, k);
  });
  if (!a.out.empty()) {  // out-of-fold predictions, row by row (rows without the features are not in it)
    Output out(a.out);
    out.stream() << "fold,truth,class";
    for (int k = 0; k < set.classes; ++k)
      out.stream() << ",p_" << nlos::class_name(static_cast<ChannelClass>(k));
    out.stream() << "\n";
    for (size_t i = 0; i < set.rows(); ++i) {
      out.stream() << folds[i] << ',' << nlos::class_name(set.y[i]) << ','
                   << nlos::class_name(nlos::most_probable(cv.p[i], set.classes));
      for (int k = 0; k < set.classes; ++k)
        out.stream() << fmt::format(",{:.6g}", cv.p[i][static_cast<size_t>(k)]);
      out.stream() << "\n";
    }
  }
  print_scores(
      cv.confusion, cv.macro_auc, cv.fold_accuracy,
      fmt::format("{} {}-fold {} cross-validation, features {}", a.kind, a.cv,
                  a.folds.empty() ? a.scheme : "(" + a.folds + ")", nlos::format_feature_list(set.features)),
      a.json);
  return 0;
}

// The UTIL static tests as one binary channel table (snr, power_dif, class) and, for grouped
// cross-validation, the test of every row as its fold: no test is ever in training and scoring.
int run_import_util(const NlosArgs& a) {
  io::Diagnostics diag = make_diagnostics(false);
  const io::UtilStaticData d = io::read_util_static(a.data, diag, a.anchor_links);
  if (d.tests.empty())
    throw std::runtime_error(a.data + ": no UTIL static test (<name>_data.csv with its pose file)");
  std::vector<io::ChannelRow> rows;
  for (const auto& l : d.links) rows.push_back(l.row);
  {
    Output out(a.out);
    io::write_channel_table(out.stream(), rows);
  }
  if (!a.write_folds.empty()) {
    Output folds(a.write_folds);
    folds.stream() << "fold,test,link\n";
    for (const auto& l : d.links)
      folds.stream() << l.test << ',' << d.tests[static_cast<size_t>(l.test)].name << ',' << l.link << "\n";
  }
  std::cout << "fold,test,condition,material,links,true_tdoa12,median_error\n";
  for (size_t i = 0; i < d.tests.size(); ++i) {
    const auto& t = d.tests[i];
    std::cout << fmt::format("{},{},{},{},{},{:.4f},{:.4f}\n", i, t.name, t.condition, t.material, t.links,
                             t.true_tdoa12, t.median_error);
  }
  std::cerr << fmt::format("rtls nlos: {} tests, {} link readings written to {}", d.tests.size(), rows.size(),
                           a.out.empty() ? "stdout" : a.out);
  if (!diag.empty()) std::cerr << "; " << diag.summary();
  std::cerr << "\n";
  return 0;
}

int run_classify(const NlosArgs& a) {
  const auto model = nlos::load_model(a.model);
  const auto& info = model->info();
  const Table t = read_table(a.data, false);
  std::vector<io::ChannelRow> kept;
  std::vector<ChannelClass> classes;
  std::vector<nlos::ClassProbabilities> probabilities;
  std::vector<double> f(info.features.size());
  int rejected = 0;
  for (const auto& r : t.rows) {
    if (const auto bad = nlos::extract_features(r.reading, info.features, f, info.power_constant)) {
      if (rejected++ < 5)
        std::cerr << fmt::format("rtls nlos: {}:{}: {}\n", a.data, r.line, nlos::describe(*bad));
      continue;
    }
    nlos::ClassProbabilities p;
    classes.push_back(model->classify(f, &p));
    probabilities.push_back(p);
    kept.push_back(r);
  }
  if (rejected > 0)
    std::cerr << fmt::format("rtls nlos: {} rows rejected, {} classified\n", rejected, kept.size());
  Output out(a.out);
  io::write_channel_table(out.stream(), kept, classes, probabilities, info.classes);
  return rejected > 0 && kept.empty() ? 1 : 0;
}

}  // namespace

void register_nlos(CLI::App& app) {
  auto a = std::make_shared<NlosArgs>();
  auto* s = app.add_subcommand("nlos", "LOS / NLOS / multipath classifiers from DW1000 diagnostics");
  s->require_subcommand(1);
  auto common = [&](CLI::App* c) {
    c->add_option("--classes", a->classes, "2 (LOS/NLOS; MP counts as NLOS) or 3 (LOS/NLOS/MP)")
        ->check(CLI::IsMember({2, 3}));
    c->add_option("--features", a->features,
                  "Feature list (names or Bielefeld columns), all, script or util");
    c->add_option("--rounds", a->rounds, "Boosting rounds (xgb)")->check(CLI::Range(1, 5000));
    c->add_option("--seed", a->seed, "Seed of the folds and the library");
    c->add_flag("--quiet", a->quiet, "No progress on stderr");
  };
  auto* train = s->add_subcommand("train", "Train a model on a labelled channel table");
  train->add_option("--data", a->data, "Labelled channel table (docs/formats.md)")->required();
  train->add_option("--model", a->kind,
                    "xgb (XGBoost), svm (libsvm), rf (OpenCV random forest), nb (OpenCV normal Bayes), "
                    "mlp (OpenCV MLP) or threshold (default xgb)");
  train->add_option("--out", a->out, "Model file to write")->required();
  train->add_option(
      "--target", a->target,
      "class (a channel classifier, default) or error (range-error regression from an error/excess column)");
  common(train);
  train->callback([a] { exit_code() = run_train(*a); });
  auto* eval = s->add_subcommand("eval", "Score a model file, or cross-validate a kind of model");
  eval->add_option("--data", a->data, "Labelled channel table")->required();
  auto* model = eval->add_option("--model", a->model, "Model file to score");
  auto* cv = eval->add_option("--cv", a->cv, "K-fold cross-validation of --kind")->check(CLI::Range(2, 100));
  model->excludes(cv);
  eval->add_option("--kind", a->kind, "Model kind for --cv: xgb, svm, rf, nb, mlp or threshold");
  eval->add_option("--scheme", a->scheme, "Folds for --cv: stratified (shuffled) or blocks (contiguous)");
  eval->add_option("--folds", a->folds, "Read the folds (CSV with a fold column, one row per data row)");
  eval->add_option("--write-folds", a->write_folds, "Write the folds used (for tools/nlos_sklearn.py)");
  eval->add_option("--predictions", a->out, "--cv: write every row's out-of-fold class and probabilities");
  eval->add_flag("--json", a->json, "Print JSON");
  common(eval);
  eval->callback([a] { exit_code() = run_eval(*a); });
  auto* util = s->add_subcommand("import-util", "The UTIL static LOS/NLOS tests as a labelled channel table");
  util->add_option("--dir", a->data,
                   "Folder of <name>_data.csv and <name>_pose.txt (../shared/data/util-nlos)")
      ->required();
  util->add_option("--out", a->out, "Channel table to write (snr, power_dif, class; default stdout)")
      ->required();
  util->add_flag("--anchor-links", a->anchor_links,
                 "Also the links between the two anchors (anchor-side logs)");
  util->add_option("--write-folds", a->write_folds,
                   "Folds file for --folds: one fold per test (and the link)");
  util->callback([a] { exit_code() = run_import_util(*a); });
  auto* classify = s->add_subcommand("classify", "Classify every row of a channel table");
  classify->add_option("--model", a->model, "Model file")->required();
  classify->add_option("--input", a->data, "Channel table")->required();
  classify->add_option("--out", a->out, "Output table with class and probabilities (default stdout)");
  classify->callback([a] { exit_code() = run_classify(*a); });
}

}  // namespace rtls::cli
