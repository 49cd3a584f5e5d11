// Shared pieces of the CLI commands: diagnostics printed as they happen, output streams.
#pragma once

#include <CLI/CLI.hpp>
#include <deque>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include "rtls/core/anchor.hpp"
#include "rtls/engine/epoch_grouping.hpp"
#include "rtls/io/diagnostics.hpp"
#include "rtls/io/importers.hpp"
#include "rtls/io/records.hpp"
#include "rtls/solve/options.hpp"

namespace rtls::cli {

/// Diagnostics that print the first `max_printed` issues to stderr as "file:line: kind: message".
/// An issue that stops the read (fatal, or an error in strict mode) is always printed.
io::Diagnostics make_diagnostics(bool strict, int max_printed = 20);

/// Whether this issue was printed by the listener of make_diagnostics (so that main does not print
/// the ReadError it becomes a second time).
bool issue_printed(const io::Issue& issue);

/// stdout for "" or "-", else the file (throws std::runtime_error naming it if it cannot be opened).
class Output {
 public:
  explicit Output(const std::string& path);
  std::ostream& stream() { return file_ ? *file_ : std::cout; }

 private:
  std::unique_ptr<std::ofstream> file_;
};

/// The `--tdoa-noise` option: "correlated", "independent", or "" for the format's default (util-tdoa
/// differences are independent, infrastructure blinks share their reference). Throws on other text.
TdoaNoise tdoa_noise_option(const std::string& text, bool util_tdoa);

/// A second measurement file merged into the main one (`--heights`: a tag's barometer, or any other
/// measurement file): its records are held per tag, and each goes in just before the first main record
/// of its tag that is not earlier, so that every tag's records stay in time order and records of equal
/// t share an epoch. It is read whole (one record per line: small next to the main file, which streams).
class SideInput {
 public:
  SideInput() = default;
  /// Any measurement format, detected from the header; "" = no side file.
  SideInput(const std::string& path, const AnchorSet& anchors, io::Diagnostics& diag);

  /// Passes to `add` the held records of `tag` up to time t.
  template <class Add>
  void before(const std::string& tag, double t, Add&& add) {
    const auto it = per_tag_.find(tag);
    if (it == per_tag_.end()) return;
    auto& q = it->second;
    while (!q.empty() && q.front().t <= t) {
      add(q.front());
      q.pop_front();
    }
  }
  /// Passes on everything still held (tags without main records, times after their last one).
  template <class Add>
  void finish(Add&& add) {
    for (auto& [tag, q] : per_tag_)
      for (; !q.empty(); q.pop_front()) add(q.front());
  }

 private:
  std::map<std::string, std::deque<io::MeasRecord>> per_tag_;
};

/// Streams the main file into `grouper` with the records of `side` merged in, then finishes the grouping.
void read_merged(io::CsvReader& reader, const AnchorSet& anchors, std::optional<io::Format> format,
                 SideInput& side, engine::EpochGrouper& grouper);

/// --height, --height-sigma and --heights of solve and track.
void add_height_options(CLI::App& command, double& height, double& height_sigma, std::string& heights);

/// `--height H --height-sigma S` in 3-D: a known mounting height as a measurement of every epoch.
/// Throws std::runtime_error for a combination that does not make sense (S without H, S with --dims 2).
std::optional<HeightMeas> mounting_height(int dims, double height, double height_sigma);

/// Progress of a long step on stderr: on a terminal a bar redrawn in place ("\r"); otherwise (a log
/// file, CI) one whole line per tenth, so that redirected output holds no carriage returns. Call
/// with the fraction done, 0 … 1.
std::function<void(double)> progress_printer(std::string label);

/// `--min-solved F` of solve and track: the fraction of epochs that must become fixes.
void add_min_solved_option(CLI::App& command, double& min_solved);
/// The exit code of a positioning run: 0, or 3 (with the reason on stderr) when it read no epoch,
/// solved none, or solved fewer than min_solved of them. A run that solves nothing must not look
/// like success to a script.
int solved_exit_code(std::string_view command, int epochs, int fixes, double min_solved);

}  // namespace rtls::cli
