#include "rtls/io/channel_table_io.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace rtls::io {
namespace {

using nlos::ChannelClass;
using nlos::Feature;

constexpr const auto& kRegisters = nlos::kRegisterFeatures;  // the derived levels are recomputed, never read

double& field_of(nlos::ChannelReading& r, Feature f) { return *nlos::register_field(r, f); }

std::optional<ChannelClass> class_by_name(std::string_view name) {
  for (int i = 0; i < nlos::kMaxClasses; ++i)
    if (name == nlos::class_name(static_cast<ChannelClass>(i))) return static_cast<ChannelClass>(i);
  return std::nullopt;
}

}  // namespace

std::vector<ChannelRow> read_channel_table(CsvReader& reader) {
  const CsvHeader& h = reader.header();
  std::array<int, kRegisters.size()> col{};
  std::array<std::string_view, kRegisters.size()> name{};  // as the file spells it, for messages
  int present = 0;
  for (size_t i = 0; i < kRegisters.size(); ++i) {
    col[i] = h.find(nlos::column_name(kRegisters[i]));
    if (col[i] < 0) col[i] = h.find(nlos::feature_name(kRegisters[i]));
    name[i] = col[i] >= 0 ? std::string_view(h.names[static_cast<size_t>(col[i])])
                          : nlos::feature_name(kRegisters[i]);
    present += col[i] >= 0;
  }
  if (present == 0) reader.require("Dist");  // fatal: names what a channel table needs
  // los: the simulator's truth in a receive-diagnostics file (1 = LOS, 0 = obstructed: NLOS).
  const int c_label = h.find("Label"), c_class = h.find("class"), c_los = h.find("los");
  const int c_error = h.find("error") >= 0 ? h.find("error") : h.find("excess");
  std::vector<ChannelRow> out;
  while (reader.next()) {
    RowParser row(reader);
    ChannelRow r;
    r.line = reader.line();
    for (size_t i = 0; i < kRegisters.size(); ++i) {
      const Feature f = kRegisters[i];
      field_of(r.reading, f) = row.number_or(col[i], name[i], kNaN);
    }
    if (row.ok()) {
      for (size_t i = 0; i < kRegisters.size(); ++i) {
        const Feature f = kRegisters[i];
        const double v = field_of(r.reading, f);
        const bool positive = f == Feature::kDist || f == Feature::kRxpacc || f == Feature::kSnr;
        if (f == Feature::kPowerDif) {  // a difference the radio computed: any sign
          if (!std::isfinite(v) && !std::isnan(v)) {
            row.fail(IssueKind::kInvalidValue, fmt::format("{} must be finite, got {}", name[i], v));
            break;
          }
          continue;
        }
        if (!std::isnan(v) && (v < 0.0 || (positive && v == 0.0))) {
          row.fail(IssueKind::kInvalidValue,
                   fmt::format("{} must be {} 0, got {}", name[i], positive ? ">" : ">=", v));
          break;
        }
      }
    }
    if (row.ok() && row.has(c_label)) {
      const double label = row.number(c_label, "Label");
      const auto c = label == std::floor(label) && std::abs(label) < 10
                         ? nlos::class_of_label(static_cast<int>(label))
                         : std::nullopt;
      if (row.ok() && !c)
        row.fail(IssueKind::kInvalidValue, fmt::format("Label must be 1, 2 or 3, got {}", label));
      r.label = c;
    } else if (row.ok() && row.has(c_class)) {
      r.label = class_by_name(row.text(c_class, "class"));
      if (!r.label) row.fail(IssueKind::kInvalidValue, "class must be LOS, NLOS or MP");
    } else if (row.ok() && row.has(c_los)) {
      const double los = row.number(c_los, "los");
      if (row.ok() && los != 0.0 && los != 1.0)
        row.fail(IssueKind::kInvalidValue, fmt::format("los must be 1 or 0, got {}", los));
      r.label = los == 1.0 ? nlos::ChannelClass::kLos : nlos::ChannelClass::kNlos;
    }
    if (row.ok())
      r.error = row.number_or(c_error, c_error >= 0 ? h.names[static_cast<size_t>(c_error)] : "error", kNaN);
    if (!row.accept()) continue;
    out.push_back(r);
  }
  return out;
}

std::vector<ChannelRow> read_channel_table(const std::filesystem::path& path, Diagnostics& diag) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_channel_table(reader);
}

void write_channel_table(std::ostream& out, std::span<const ChannelRow> rows,
                         std::span<const ChannelClass> classes,
                         std::span<const nlos::ClassProbabilities> probabilities, int n_classes) {
  // The table's twelve, and the UTIL tag's two when a row has them.
  nlos::FeatureList columns = nlos::all_features();
  const bool util = std::any_of(rows.begin(), rows.end(), [](const ChannelRow& r) {
    return !std::isnan(r.reading.snr) || !std::isnan(r.reading.power_dif);
  });
  if (util)
    for (Feature f : nlos::util_features()) columns.push_back(f);
  for (Feature f : columns) out << nlos::feature_name(f) << ',';
  out << "class";
  if (!probabilities.empty())
    for (int k = 0; k < n_classes; ++k) out << ",p_" << nlos::class_name(static_cast<ChannelClass>(k));
  out << '\n';
  auto num = [](double v) { return std::isnan(v) ? std::string() : fmt::format("{}", v); };
  for (size_t i = 0; i < rows.size(); ++i) {
    for (Feature f : columns) out << num(nlos::feature_value(rows[i].reading, f)) << ',';
    const std::optional<ChannelClass> c = i < classes.size() ? std::optional(classes[i]) : rows[i].label;
    if (c) out << nlos::class_name(*c);
    if (i < probabilities.size())
      for (int k = 0; k < n_classes; ++k) out << ',' << num(probabilities[i][static_cast<size_t>(k)]);
    out << '\n';
  }
}

}  // namespace rtls::io
