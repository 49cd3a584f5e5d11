// Runs gnuplot as a subprocess on a script file. The binary is `gnuplot` on the PATH, or $RTLS_GNUPLOT.
// A missing gnuplot or a failing script throws ReportError with gnuplot's own message.
#pragma once

#include <filesystem>
#include <stdexcept>

namespace rtls::report {

class ReportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `gnuplot script` in the script's folder; throws ReportError on failure.
void run_gnuplot(const std::filesystem::path& script);

}  // namespace rtls::report
