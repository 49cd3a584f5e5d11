#include "rtls/report/report.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "rtls/report/gnuplot.hpp"

namespace rtls::report {

namespace {

namespace fs = std::filesystem;

std::ofstream open_out(const fs::path& p) {
  std::ofstream f(p);
  if (!f) throw ReportError(fmt::format("{}: cannot write", p.string()));
  return f;
}

// gnuplot string literal (single quotes; a quote is doubled).
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

constexpr const char* kTerminal = "set terminal pngcairo size 760,460 font 'Sans,9'\n";

struct Prepared {
  std::vector<eval::MatchedPoint> points;
  eval::EvalReport report;
};

std::vector<Prepared> prepare(const ReportInput& in) {
  std::vector<Prepared> sets;
  for (const EstimateSet& e : in.estimates) {
    Prepared p;
    p.points = eval::match_to_truth(e.points, in.truth, in.options.match).points;
    if (p.points.empty())
      throw ReportError(
          fmt::format("{}: no estimate matched the truth in time (check the files and --offset)", e.label));
    p.report = eval::evaluate(e.points, in.truth, in.options);
    if (p.report.dims == 2)
      for (auto& m : p.points) m.estimate.z() = m.truth.z() = 0.0;
    sets.push_back(std::move(p));
  }
  return sets;
}

// One block per tag (a blank line between), so that gnuplot's lines never join two tags' tracks.
template <class Point>
std::vector<Point> by_tag(std::vector<Point> points) {
  std::stable_sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.tag < b.tag; });
  return points;
}

void write_truth_and_anchors(const ReportInput& in, const fs::path& dir) {
  const auto truth = by_tag(in.truth);
  auto f = open_out(dir / "data" / "truth.dat");
  for (size_t i = 0; i < truth.size(); ++i) {
    const auto& p = truth[i];
    if (i > 0 && p.tag != truth[i - 1].tag) f << "\n";
    fmt::print(f, "{} {} {} {}\n", p.t, p.p.x(), p.p.y(), std::isfinite(p.p.z()) ? p.p.z() : 0.0);
  }
  auto a = open_out(dir / "data" / "anchors.dat");
  for (const Anchor& an : in.anchors.all())
    fmt::print(a, "{} {} {}\n", an.position.x(), an.position.y(), an.id);
}

// est<k>.dat: t − t0, estimate, error vector, error norm; cdf<k>.dat: the sorted norms and their fraction.
void write_estimate_set(const Prepared& set, size_t k, double t0, const fs::path& dir) {
  auto f = open_out(dir / "data" / fmt::format("est{}.dat", k));
  std::vector<double> norms;
  const auto points = by_tag(set.points);
  for (size_t i = 0; i < points.size(); ++i) {
    const auto& m = points[i];
    if (i > 0 && m.tag != points[i - 1].tag) f << "\n";
    const Vec3 e = m.estimate - m.truth;
    norms.push_back(e.norm());
    fmt::print(f, "{} {} {} {} {} {} {} {}\n", m.t - t0, m.estimate.x(), m.estimate.y(), m.estimate.z(),
               e.x(), e.y(), e.z(), e.norm());
  }
  std::sort(norms.begin(), norms.end());
  auto c = open_out(dir / "data" / fmt::format("cdf{}.dat", k));
  for (size_t i = 0; i < norms.size(); ++i)
    fmt::print(c, "{} {}\n", norms[i], static_cast<double>(i + 1) / static_cast<double>(norms.size()));
}

struct Script {
  const ReportInput& in;
  size_t sets;
  bool has_z;
  double t0;
  std::string s = kTerminal;

  std::string label(size_t k) const { return quoted(in.estimates[k].label); }

  void top_view() {
    s += "set grid\nset key outside right top\n";
    s += "set output 'trajectory.png'\nset title " + quoted(in.title + ": top view") +
         "\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\n";
    s += "plot 'data/truth.dat' using 2:3 with lines lw 2 lc rgb '#444444' title 'truth'";
    for (size_t k = 0; k < sets; ++k)
      s += fmt::format(", 'data/est{}.dat' using 2:3 with points pt 7 ps 0.4 title {}", k, label(k));
    if (!in.anchors.empty())
      s += ", 'data/anchors.dat' using 1:2 with points pt 9 ps 2 lc rgb '#cc0000' title 'anchors', "
           "'data/anchors.dat' using 1:2:3 with labels offset 1.2,1.0 notitle";
    s += "\nset size noratio\n";
  }
  void height() {  // floors marked as dashed lines
    s += "set output 'height.png'\nset title " + quoted(in.title + ": height over time") +
         "\nset xlabel 't [s]'\nset ylabel 'z [m]'\n";
    for (double f : in.floors)
      s += fmt::format(
          "set arrow from graph 0, first {0} to graph 1, first {0} nohead dt 2 lc rgb '#999999'\n", f);
    s += fmt::format("plot 'data/truth.dat' using ($1-{}):4 with lines lw 2 lc rgb '#444444' title 'truth'",
                     t0);
    for (size_t k = 0; k < sets; ++k)
      s += fmt::format(", 'data/est{}.dat' using 1:4 with points pt 7 ps 0.4 title {}", k, label(k));
    s += "\nunset arrow\n";
  }
  void cdf() {
    s += "set output 'cdf.png'\nset title " +
         quoted(in.title + fmt::format(": {}-D error CDF", has_z ? 3 : 2)) +
         "\nset xlabel 'error [m]'\nset ylabel 'fraction'\nset yrange [0:1]\n";
    s += "plot ";
    for (size_t k = 0; k < sets; ++k)
      s += fmt::format("{}'data/cdf{}.dat' using 1:2 with steps lw 2 title {}", k ? ", " : "", k, label(k));
    s += "\nset yrange [*:*]\n";
  }
  void axis_error() {
    const int axes = has_z ? 3 : 2;
    s += "set terminal pngcairo size 760,640 font 'Sans,9'\nset output 'axis_error.png'\n";
    s += fmt::format("unset title\nset key inside right top\nset multiplot layout {},1 title {}\n", axes,
                     quoted(in.title + ": error per axis"));
    const char* names[] = {"x", "y", "z"};
    for (int a = 0; a < axes; ++a) {
      s += fmt::format("set ylabel 'e_{} [m]'\nset xlabel '{}'\n", names[a], a == axes - 1 ? "t [s]" : "");
      s += "plot ";
      for (size_t k = 0; k < sets; ++k)
        s += fmt::format("{}'data/est{}.dat' using 1:{} with lines title {}", k ? ", " : "", k, 5 + a,
                         label(k));
      s += "\n";
    }
    s += "unset multiplot\n";
  }
};

void write_html(const ReportInput& in, const std::vector<Prepared>& sets, bool has_z, ReportOutput& out,
                const fs::path& dir) {
  auto h = open_out(dir / "report.html");
  fmt::print(
      h,
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title>\n"
      "<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}"
      "td,th{{border:1px solid #bbb;padding:4px 8px;text-align:right}}img{{max-width:100%}}</style>"
      "</head><body>\n<h1>{0}</h1>\n<h2>Metrics</h2>\n<table>\n<tr><th>estimate</th><th>n</th><th>dims</th>"
      "<th>rmse_2d</th><th>rmse_3d</th><th>mean</th><th>median</th><th>p90</th><th>p95</th><th>max</th>"
      "<th>mrse</th><th>not scored</th></tr>\n",
      html_escape(in.title));
  for (size_t k = 0; k < sets.size(); ++k) {
    const auto& r = sets[k].report;
    const auto& st = r.pooled;
    fmt::print(h,
               "<tr><td style=\"text-align:left\">{}</td><td>{}</td><td>{}</td><td>{:.3f}</td><td>{}</td>"
               "<td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</"
               "td><td>{}</td></tr>\n",
               html_escape(in.estimates[k].label), st.n, r.dims, st.rmse_2d,
               std::isnan(st.rmse_3d) ? std::string("&ndash;") : fmt::format("{:.3f}", st.rmse_3d),
               st.mean_3d, st.median_3d, st.p90_3d, st.p95_3d, st.max_3d, st.mrse, r.counts.skipped());
    out.reports.push_back(r);
  }
  fmt::print(h, "</table>\n<p>Errors in metres (docs/formats.md, Evaluation). {}</p>\n",
             has_z ? "" : "Scored in 2-D (some points have no z).");
  for (const auto& img : out.images)
    fmt::print(h, "<h2>{0}</h2>\n<img src=\"{0}\" alt=\"{0}\">\n", img.filename().string());
  fmt::print(h, "</body></html>\n");
  out.html = dir / "report.html";
}

}  // namespace

ReportOutput write_report(const ReportInput& in, const fs::path& dir) {
  if (in.estimates.empty()) throw ReportError("no estimates to report");
  fs::create_directories(dir / "data");
  const std::vector<Prepared> sets = prepare(in);
  const bool has_z =
      std::all_of(sets.begin(), sets.end(), [](const Prepared& p) { return p.report.dims == 3; });
  const double t0 = in.truth.empty() ? 0.0 : in.truth.front().t;
  write_truth_and_anchors(in, dir);
  for (size_t k = 0; k < sets.size(); ++k) write_estimate_set(sets[k], k, t0, dir);

  Script gp{in, sets.size(), has_z, t0};
  gp.top_view();
  if (has_z) gp.height();
  gp.cdf();
  gp.axis_error();
  {
    auto f = open_out(dir / "plots.gp");
    f << gp.s;
  }
  run_gnuplot(dir / "plots.gp");

  ReportOutput out;
  out.images = {dir / "trajectory.png"};
  if (has_z) out.images.push_back(dir / "height.png");
  out.images.push_back(dir / "cdf.png");
  out.images.push_back(dir / "axis_error.png");
  write_html(in, sets, has_z, out, dir);
  return out;
}

}  // namespace rtls::report
