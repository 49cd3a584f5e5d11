#include "cli_common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <stdexcept>

#include "rtls/io/importers.hpp"

namespace rtls::cli {

namespace {

std::string& last_printed() {
  static std::string text;
  return text;
}

}  // namespace

io::Diagnostics make_diagnostics(bool strict, int max_printed) {
  io::Diagnostics diag(strict ? io::Policy::kStrict : io::Policy::kLenient);
  auto printed = std::make_shared<int>(0);
  diag.set_listener([printed, max_printed, strict](const io::Issue& issue) {
    const io::Severity s = io::severity(issue.kind);
    const bool stops = s == io::Severity::kFatal || (strict && s == io::Severity::kError);
    if (*printed < max_printed || stops) {
      last_printed() = issue.str();
      std::cerr << last_printed() << "\n";
    } else if (*printed == max_printed) {
      std::cerr << "(further issues are counted, not printed)\n";
    }
    ++*printed;
  });
  return diag;
}

bool issue_printed(const io::Issue& issue) { return issue.str() == last_printed(); }

Output::Output(const std::string& path) {
  if (path.empty() || path == "-") return;
  file_ = std::make_unique<std::ofstream>(path);
  if (!*file_) throw std::runtime_error("cannot open output file '" + path + "'");
}

TdoaNoise tdoa_noise_option(const std::string& text, bool util_tdoa) {
  if (text == "independent" || (text.empty() && util_tdoa)) return TdoaNoise::kIndependent;
  if (text == "correlated" || text.empty()) return TdoaNoise::kCorrelated;
  throw std::runtime_error("--tdoa-noise must be correlated or independent");
}

SideInput::SideInput(const std::string& path, const AnchorSet& anchors, io::Diagnostics& diag) {
  if (path.empty()) return;
  // The readers keep each tag's records in time order (a row going back in time is reported), which
  // before() relies on.
  io::read_measurements(path, anchors, diag, std::nullopt,
                        [this](io::MeasRecord&& r) { per_tag_[r.tag].push_back(std::move(r)); });
}

void add_height_options(CLI::App& command, double& height, double& height_sigma, std::string& heights) {
  command.add_option("--height", height, "Tag height for --dims 2 (or, with --height-sigma, a 3-D prior), m");
  command.add_option(
      "--height-sigma", height_sigma,
      "Use --height as a measurement of this 1 sigma in every 3-D epoch (a known mounting height), m");
  command.add_option(
      "--heights", heights,
      "A second measurement file merged in per tag and time, e.g. barometer heights t,tag,z[,sigma]");
}

void read_merged(io::CsvReader& reader, const AnchorSet& anchors, std::optional<io::Format> format,
                 SideInput& side, engine::EpochGrouper& grouper) {
  const auto add = [&](const io::MeasRecord& r) { grouper.add(r); };
  io::read_measurements(reader, anchors, format, [&](io::MeasRecord&& r) {
    side.before(r.tag, r.t, add);
    grouper.add(r);
  });
  side.finish(add);
  grouper.finish();
}

std::optional<HeightMeas> mounting_height(int dims, double height, double height_sigma) {
  if (height_sigma == 0.0) return std::nullopt;
  if (!(height_sigma > 0.0) || !std::isfinite(height_sigma))
    throw std::runtime_error("--height-sigma must be a positive number of metres");
  if (dims == 2)
    throw std::runtime_error("--height-sigma is for --dims 3 (--dims 2 holds the height exactly)");
  if (!std::isfinite(height))
    throw std::runtime_error("--height-sigma needs --height H (the mounting height, m)");
  HeightMeas h;
  h.z = height;
  h.sigma = height_sigma;
  return h;
}

void add_min_solved_option(CLI::App& command, double& min_solved) {
  command
      .add_option("--min-solved", min_solved,
                  "Exit 3 when fewer than this fraction of the epochs become fixes (default: only when "
                  "none does)")
      ->check(CLI::Range(0.0, 1.0));
}

int solved_exit_code(std::string_view command, int epochs, int fixes, double min_solved) {
  if (epochs == 0) {
    std::cerr << fmt::format("rtls {}: error: no epoch was read (is the input empty, or every record bad?)\n",
                             command);
    return 3;
  }
  if (fixes == 0) {
    std::cerr << fmt::format("rtls {}: error: nothing was solved (0 fixes from {} epochs; reasons above)\n",
                             command, epochs);
    return 3;
  }
  const double solved = static_cast<double>(fixes) / epochs;
  if (solved < min_solved) {
    std::cerr << fmt::format("rtls {}: error: {:.1f} % of the epochs solved, below --min-solved {:.1f} %\n",
                             command, 100.0 * solved, 100.0 * min_solved);
    return 3;
  }
  return 0;
}

std::function<void(double)> progress_printer(std::string label) {
  const bool tty = isatty(STDERR_FILENO) != 0;
  return [label = std::move(label), tty, last = -1](double f) mutable {
    const int pct = std::clamp(static_cast<int>(f * 100.0), 0, 100);
    if (tty) {
      if (pct == last) return;
      last = pct;
      const int bar = pct * 40 / 100;
      std::cerr << fmt::format("\r{}[{:<40}] {:3d} %", label, std::string(static_cast<size_t>(bar), '#'), pct)
                << (pct >= 100 ? "\n" : "") << std::flush;
      return;
    }
    const int step = pct / 10;  // a line per tenth
    if (step == last) return;
    last = step;
    std::cerr << fmt::format("{}{} %\n", label, step * 10) << std::flush;
  };
}

}  // namespace rtls::cli
