#include "rtls/io/rx_diagnostics_io.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <string>

namespace rtls::io {

std::vector<RxDiagnostics> read_rx_diagnostics(CsvReader& reader) {
  const int c_t = reader.require("t"), c_tag = reader.require("tag"), c_anchor = reader.require("anchor");
  const int c_fp = reader.require("fp_power"), c_rx = reader.require("rx_power");
  const CsvHeader& h = reader.header();
  const int c_f1 = h.find("fp_ampl1"), c_f2 = h.find("fp_ampl2"), c_f3 = h.find("fp_ampl3");
  const int c_cir = h.find("cir_power"), c_n = h.find("rxpacc"), c_noise = h.find("std_noise");
  const int c_los = h.find("los"), c_excess = h.find("excess");
  std::vector<RxDiagnostics> out;
  TimeOrder order;
  while (reader.next()) {
    RowParser row(reader);
    RxDiagnostics d;
    d.t = row.number(c_t, "t");
    d.tag = std::string(row.text(c_tag, "tag"));
    d.anchor = std::string(row.text(c_anchor, "anchor"));
    d.fp_power = row.number(c_fp, "fp_power");
    d.rx_power = row.number(c_rx, "rx_power");
    d.fp_ampl1 = row.number_or(c_f1, "fp_ampl1", kNaN);
    d.fp_ampl2 = row.number_or(c_f2, "fp_ampl2", kNaN);
    d.fp_ampl3 = row.number_or(c_f3, "fp_ampl3", kNaN);
    d.cir_power = row.number_or(c_cir, "cir_power", kNaN);
    d.rxpacc = row.number_or(c_n, "rxpacc", kNaN);
    d.std_noise = row.number_or(c_noise, "std_noise", kNaN);
    const double los = row.number_or(c_los, "los", -1.0);
    d.excess = row.number_or(c_excess, "excess", kNaN);
    if (row.ok() && row.has(c_los) && los != 0.0 && los != 1.0)
      row.fail(IssueKind::kInvalidValue, fmt::format("los must be 0 or 1, got {}", los));
    if (row.ok() && (d.excess < 0.0 || d.rxpacc < 0.0))
      row.fail(IssueKind::kInvalidValue, "excess and rxpacc must be >= 0");
    row.check_time(order, d.tag, d.t);
    if (!row.accept()) continue;
    d.los = static_cast<int>(los);
    out.push_back(std::move(d));
  }
  return out;
}

std::vector<RxDiagnostics> read_rx_diagnostics(const std::filesystem::path& path, Diagnostics& diag) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_rx_diagnostics(reader);
}

namespace {
std::string opt(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }
}  // namespace

void write_rx_diagnostics(std::ostream& out, std::span<const RxDiagnostics> rows) {
  out << "t,tag,anchor,fp_power,rx_power,fp_ampl1,fp_ampl2,fp_ampl3,cir_power,rxpacc,std_noise,los,excess\n";
  for (const auto& d : rows)
    fmt::print(out, "{},{},{},{},{},{},{},{},{},{},{},{},{}\n", d.t, d.tag, d.anchor, d.fp_power, d.rx_power,
               opt(d.fp_ampl1), opt(d.fp_ampl2), opt(d.fp_ampl3), opt(d.cir_power), opt(d.rxpacc),
               opt(d.std_noise), d.los < 0 ? std::string() : std::to_string(d.los), opt(d.excess));
}

}  // namespace rtls::io
