#include "rtls/io/fixes_io.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <array>
#include <cmath>

namespace rtls::io {
namespace {

constexpr std::string_view kHeader =
    "t,tag,x,y,z,cxx,cxy,cxz,cyy,cyz,czz,method,n_meas,residual,flags,iterations,anchors";

std::string join_ids(const std::vector<std::string>& ids) {
  std::string out;
  for (const auto& id : ids) {
    if (!out.empty()) out += ';';
    out += id;
  }
  return out;
}

std::vector<std::string> split_ids(std::string_view text) {
  std::vector<std::string> out;
  while (!text.empty()) {
    const auto semi = text.find(';');
    if (const auto id = text.substr(0, semi); !id.empty()) out.emplace_back(id);
    if (semi == std::string_view::npos) break;
    text.remove_prefix(semi + 1);
  }
  return out;
}

int integer(RowParser& row, int col, std::string_view name) {
  const double v = row.number_or(col, name, 0.0);
  if (!row.ok()) return 0;
  if (v != std::floor(v) || std::fabs(v) > 1e9) {
    row.fail(IssueKind::kMalformed, fmt::format("'{}' is not an integer: {}", name, v));
    return 0;
  }
  return static_cast<int>(v);
}

}  // namespace

std::string_view fixes_header() { return kHeader; }

void write_fixes_header(std::ostream& out) { out << kHeader << '\n'; }

void write_fix(std::ostream& out, const Fix& f) {
  const Mat3& c = f.cov;
  fmt::print(out, "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", f.t, f.tag, f.p.x(), f.p.y(),
             f.p.z(), c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2), method_name(f.method), f.n_meas,
             f.residual, flags_to_string(f.flags), f.iterations, join_ids(f.anchors));
}

void write_fixes(std::ostream& out, std::span<const Fix> fixes) {
  write_fixes_header(out);
  for (const auto& f : fixes) write_fix(out, f);
}

std::vector<Fix> read_fixes(CsvReader& reader) {
  const CsvHeader& h = reader.header();
  const int c_t = reader.require("t");
  const int c_tag = reader.require("tag");
  const int c_x = reader.require("x");
  const int c_y = reader.require("y");
  const int c_z = reader.require("z");
  const int c_method = reader.require("method");
  constexpr std::array<std::string_view, 6> kCov{"cxx", "cxy", "cxz", "cyy", "cyz", "czz"};
  constexpr std::array<std::pair<int, int>, 6> kCell{{{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}}};
  std::array<int, 6> c_cov{};
  for (size_t i = 0; i < kCov.size(); ++i) c_cov[i] = h.find(kCov[i]);
  const int c_n = h.find("n_meas");
  const int c_res = h.find("residual");
  const int c_flags = h.find("flags");
  const int c_iter = h.find("iterations");
  const int c_anchors = h.find("anchors");

  std::vector<Fix> out;
  TimeOrder order;
  while (reader.next()) {
    RowParser row(reader);
    Fix f;
    f.t = row.number(c_t, "t");
    f.tag = std::string(row.text(c_tag, "tag"));
    f.p = {row.number(c_x, "x"), row.number(c_y, "y"), row.number(c_z, "z")};
    for (size_t i = 0; i < kCov.size(); ++i) {
      const double v = row.has(c_cov[i]) ? row.any_number(c_cov[i], kCov[i]) : kNaN;
      f.cov(kCell[i].first, kCell[i].second) = v;
      f.cov(kCell[i].second, kCell[i].first) = v;
    }
    const std::string_view method = row.text(c_method, "method");
    if (row.ok()) {
      if (const auto m = method_from_name(method))
        f.method = *m;
      else
        row.fail(IssueKind::kMalformed, fmt::format("unknown method '{}'", excerpt(method)));
    }
    f.n_meas = integer(row, c_n, "n_meas");
    f.residual = row.has(c_res) ? row.any_number(c_res, "residual") : kNaN;
    const std::string_view flags = row.text_or(c_flags, "");
    if (row.ok()) {
      if (const auto bits = flags_from_string(flags))
        f.flags = *bits;
      else
        row.fail(IssueKind::kMalformed, fmt::format("unknown flag in '{}'", excerpt(flags)));
    }
    f.iterations = integer(row, c_iter, "iterations");
    f.anchors = split_ids(row.text_or(c_anchors, ""));
    row.check_time(order, f.tag, f.t);
    if (!row.accept()) continue;
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<Fix> read_fixes(const std::filesystem::path& path, Diagnostics& diag) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_fixes(reader);
}

}  // namespace rtls::io
