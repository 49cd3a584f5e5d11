// Shared pieces of the CLI commands: diagnostics printed as they happen, output streams.
#pragma once

#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "rtls/io/diagnostics.hpp"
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

}  // namespace rtls::cli
