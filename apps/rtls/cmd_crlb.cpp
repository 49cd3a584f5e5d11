// rtls crlb: the Cramér–Rao bound and DOPs of an anchor layout at points or over a grid.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/csv.hpp"
#include "rtls/quality/crlb.hpp"
#include "rtls/quality/dop.hpp"
#include "rtls/quality/grid.hpp"
#include "rtls/quality/measurement_set.hpp"

namespace rtls::cli {
namespace {

struct CrlbArgs {
  std::string anchors, points, grid, measurement, ref;
  double sigma = 0.0;
  int dims = 3;
  double height = kNaN;
  bool json = false;
};

// Points CSV with columns x, y and (optionally) z; bad rows are reported and skipped.
std::vector<Vec3> read_points(const std::string& path, io::Diagnostics& diag, double default_z) {
  std::ifstream in = io::open_input(path, diag);
  io::CsvReader reader(in, path, diag);
  const int cx = reader.require("x"), cy = reader.require("y"), cz = reader.header().find("z");
  std::vector<Vec3> out;
  while (reader.next()) {
    io::RowParser row(reader);
    const Vec3 p(row.number(cx, "x"), row.number(cy, "y"), row.number_or(cz, "z", default_z));
    if (row.accept()) out.push_back(p);
  }
  return out;
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

int run(const CrlbArgs& a) {
  io::Diagnostics diag = make_diagnostics(false);
  const AnchorSet anchors = io::read_anchors(a.anchors, diag);
  if (anchors.size() < 2) throw std::runtime_error("need at least two anchors in " + a.anchors);
  if (!(a.sigma > 0)) throw std::runtime_error("--sigma must be positive");
  quality::MeasurementSet set;
  if (a.measurement == "toa") {
    set = quality::toa_set(anchors, a.sigma);
  } else if (a.measurement == "tdoa") {
    int ref = 0;
    if (!a.ref.empty()) {
      const auto r = anchors.find(a.ref);
      if (!r) throw std::runtime_error("--ref: no anchor '" + a.ref + "' in " + a.anchors);
      ref = *r;
    }
    set = quality::tdoa_set_common_reference(anchors, ref, a.sigma);
  } else if (a.measurement == "aoa") {
    set = quality::aoa_set(anchors, a.sigma);
  } else {
    throw std::runtime_error("--measurement must be toa, tdoa or aoa");
  }
  const int dims = a.dims;
  std::vector<Vec3> pts;
  if (!a.points.empty()) {
    pts = read_points(a.points, diag, std::isfinite(a.height) ? a.height : 0.0);
  } else {
    const auto g = quality::parse_grid(a.grid);
    if (!g)
      throw std::runtime_error("--grid must be x0:x1:dx,y0:y1:dy,z0:z1:dz (at most 1e6 points): '" + a.grid +
                               "'");
    for (const auto& gp : quality::evaluate_grid(anchors, set.view(), *g, NoiseModel{}, dims))
      pts.push_back(gp.p);
  }
  if (dims == 2 && std::isfinite(a.height))
    for (auto& p : pts) p.z() = a.height;
  nlohmann::json out = nlohmann::json::array();
  if (!a.json)
    fmt::print("{:>9} {:>9} {:>9} {:>10} {:>8} {:>8} {:>8} {:>8}  status\n", "x", "y", "z", "crlb_rms",
               "gdop", "pdop", "hdop", "vdop");
  for (const Vec3& p : pts) {
    const quality::Crlb c = quality::crlb(anchors, set.view(), p, NoiseModel{}, dims);
    const quality::Dop d = quality::dop(anchors, set.view(), p, dims);
    const double rms = c.status == quality::CrlbStatus::kOk ? c.rms : std::numeric_limits<double>::infinity();
    if (a.json) {
      out.push_back({{"x", p.x()},
                     {"y", p.y()},
                     {"z", p.z()},
                     {"crlb_rms", number(rms)},
                     {"gdop", number(d.gdop)},
                     {"pdop", number(d.pdop)},
                     {"hdop", number(d.hdop)},
                     {"vdop", number(d.vdop)},
                     {"sigma_x", number(c.sigma.x())},
                     {"sigma_y", number(c.sigma.y())},
                     {"sigma_z", number(c.sigma.z())},
                     {"status", quality::crlb_status_name(c.status)}});
    } else {
      fmt::print("{:9.3f} {:9.3f} {:9.3f} {:10.5f} {:8.3f} {:8.3f} {:8.3f} {:8.3f}  {}\n", p.x(), p.y(),
                 p.z(), rms, d.gdop, d.pdop, d.hdop, d.vdop, quality::crlb_status_name(c.status));
    }
  }
  if (a.json) fmt::print("{}\n", nlohmann::json{{"points", out}}.dump());
  return 0;
}

}  // namespace

void register_crlb(CLI::App& app) {
  auto a = std::make_shared<CrlbArgs>();
  auto* s = app.add_subcommand("crlb", "Cramér–Rao bound and DOPs of an anchor layout");
  s->add_option("--anchors", a->anchors, "Anchors CSV")->required();
  auto* pts = s->add_option("--points", a->points, "Points CSV x,y,z");
  auto* grid = s->add_option("--grid", a->grid, "Grid x0:x1:dx,y0:y1:dy,z0:z1:dz");
  pts->excludes(grid);
  s->add_option("--measurement", a->measurement, "toa|tdoa|aoa")->required();
  s->add_option(
       "--sigma", a->sigma,
       "1 sigma: m per range (toa), m per anchor arrival (tdoa: each difference has 2 S^2), rad (aoa)")
      ->required();
  s->add_option("--ref", a->ref, "TDOA reference anchor id (default: the first in the file)");
  s->add_option("--dims", a->dims, "3 or 2 (fixed height)")->check(CLI::IsMember({2, 3}));
  s->add_option("--height", a->height, "Height for --dims 2, and for points without z");
  s->add_flag("--json", a->json, "Print JSON {\"points\":[...]}");
  s->callback([a, pts, grid] {
    if (pts->count() == 0 && grid->count() == 0) throw CLI::RequiredError("--points or --grid");
    exit_code() = run(*a);
  });
}

}  // namespace rtls::cli
