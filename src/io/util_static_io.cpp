#include "rtls/io/util_static_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "rtls/core/types.hpp"

namespace rtls::io {
namespace {

struct LinkColumns {
  const char* link;
  const char* snr;
  const char* power_dif;
};
// The tag's two links first (read always), then the anchors' (with anchor_links).
constexpr std::array<LinkColumns, 4> kLinks{{{"an1-tag", "snr_an1", "power_dif_an1"},
                                             {"an2-tag", "snr_an2", "power_dif_an2"},
                                             {"an2-an1", "an1_rx_snr", "an1_rx_powerdif"},
                                             {"an1-an2", "an2_rx_snr", "an2_rx_powerdif"}}};

bool blocked(const std::string& condition, std::string_view link) {
  if (condition == "anTag") return link == "an1-tag";
  if (condition == "anAn") return link == "an2-an1" || link == "an1-an2";
  return false;
}

// "metal-anTag-data1" → (anTag, metal); LOS tests → (los, none).
std::pair<std::string, std::string> condition_of(const std::string& name) {
  for (const char* c : {"anTag", "anAn"}) {
    const std::string key = std::string("-") + c + "-";
    const auto at = name.find(key);
    if (at != std::string::npos) return {c, name.substr(0, at)};
  }
  return {"los", "none"};
}

// The three positions of a pose file; false (and a report) if one is missing.
bool read_pose(const std::filesystem::path& path, Vec3& an1, Vec3& an2, Vec3& tag, Diagnostics& diag) {
  std::ifstream in(path);
  if (!in) {
    diag.report(path.string(), 0, IssueKind::kMissingColumn, "cannot open the pose file");
    return false;
  }
  std::map<std::string, Vec3> p;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::stringstream s(line);
    std::string key, v[3];
    if (!std::getline(s, key, ',')) continue;
    if (key != "an1_p" && key != "an2_p" && key != "tag_p") continue;
    Vec3 x;
    bool ok = true;
    for (int i = 0; i < 3 && ok; ++i) {
      ok = static_cast<bool>(std::getline(s, v[i], ','));
      char* end = nullptr;
      if (ok) x[i] = std::strtod(v[i].c_str(), &end);
      ok = ok && end != v[i].c_str() && std::isfinite(x[i]);
    }
    if (!ok) {
      diag.report(path.string(), n, IssueKind::kMalformed, key + " needs three finite numbers");
      return false;
    }
    p[key] = x;
  }
  for (const char* k : {"an1_p", "an2_p", "tag_p"})
    if (!p.contains(k)) {
      diag.report(path.string(), 0, IssueKind::kMissingColumn, std::string("no ") + k + " line");
      return false;
    }
  an1 = p["an1_p"];
  an2 = p["an2_p"];
  tag = p["tag_p"];
  return true;
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  const double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m)));
}

void read_test(const std::filesystem::path& data, UtilStaticTest& test, int index, bool anchor_links,
               UtilStaticData& out, Diagnostics& diag) {
  auto in = open_input(data, diag);
  CsvReader reader(in, data.string(), diag);
  const CsvHeader& h = reader.header();
  std::array<int, 4> snr{}, pdif{};
  for (size_t i = 0; i < kLinks.size(); ++i) {
    snr[i] = reader.require(kLinks[i].snr);
    pdif[i] = reader.require(kLinks[i].power_dif);
  }
  const int c_tdoa = h.find("tdoa12");
  std::vector<double> errors;
  while (reader.next()) {
    RowParser row(reader);
    std::array<double, 4> s{}, p{};
    for (size_t i = 0; i < kLinks.size(); ++i) {
      s[i] = row.number_or(snr[i], kLinks[i].snr, kNaN);
      p[i] = row.number_or(pdif[i], kLinks[i].power_dif, kNaN);
    }
    const double tdoa = row.number_or(c_tdoa, "tdoa12", kNaN);
    for (size_t i = 0; i < kLinks.size() && row.ok(); ++i)
      if (!std::isnan(s[i]) && !(s[i] > 0.0))
        row.fail(IssueKind::kInvalidValue, fmt::format("{} must be > 0, got {}", kLinks[i].snr, s[i]));
    if (!row.accept()) continue;
    if (!std::isnan(tdoa)) errors.push_back(tdoa - test.true_tdoa12);
    for (size_t i = 0; i < (anchor_links ? kLinks.size() : 2); ++i) {
      if (std::isnan(s[i]) || std::isnan(p[i])) continue;  // this link's columns have ended
      UtilStaticLink l;
      l.row.reading.snr = s[i];
      l.row.reading.power_dif = p[i];
      l.row.label =
          blocked(test.condition, kLinks[i].link) ? nlos::ChannelClass::kNlos : nlos::ChannelClass::kLos;
      l.row.line = reader.line();
      l.test = index;
      l.link = kLinks[i].link;
      out.links.push_back(std::move(l));
      ++test.links;
    }
  }
  test.tdoa_samples = static_cast<int>(errors.size());
  test.median_error = median(std::move(errors));
}

}  // namespace

UtilStaticData read_util_static(const std::filesystem::path& dir, Diagnostics& diag, bool anchor_links) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 9 && n.ends_with("_data.csv")) files.push_back(e.path());
  }
  if (ec) diag.report(dir.string(), 0, IssueKind::kMissingColumn, "cannot list the folder: " + ec.message());
  std::sort(files.begin(), files.end());
  UtilStaticData out;
  for (const auto& f : files) {
    UtilStaticTest t;
    t.name = f.filename().string();
    t.name.resize(t.name.size() - 9);
    std::tie(t.condition, t.material) = condition_of(t.name);
    const size_t before = out.links.size();
    try {
      Vec3 an1, an2, tag;
      if (!read_pose(dir / (t.name + "_pose.txt"), an1, an2, tag, diag)) continue;
      t.true_tdoa12 = (tag - an2).norm() - (tag - an1).norm();
      read_test(f, t, static_cast<int>(out.tests.size()), anchor_links, out, diag);
    } catch (const ReadError&) {
      out.links.resize(before);  // a fatal problem of this test (reported): the others still count
      continue;
    }
    out.tests.push_back(std::move(t));
  }
  return out;
}

}  // namespace rtls::io
