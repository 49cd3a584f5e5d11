#include "rtls/report/gnuplot.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace rtls::report {

void run_gnuplot(const std::filesystem::path& script) {
  const char* env = std::getenv("RTLS_GNUPLOT");
  const std::string binary = env && *env ? env : "gnuplot";
  const auto abs = std::filesystem::absolute(script);
  const auto dir = abs.parent_path();
  const auto err = dir / (script.filename().string() + ".err");
  // The script names its files relative to its folder, so gnuplot runs there.
  const std::string cmd = fmt::format("cd '{}' && '{}' '{}' 2>'{}' </dev/null", dir.string(), binary,
                                      abs.filename().string(), err.string());
  const int status = std::system(cmd.c_str());
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 127)
    throw ReportError(fmt::format(
        "gnuplot not found ('{}'): install gnuplot (Debian: gnuplot-nox) or set RTLS_GNUPLOT", binary));
  if (code != 0)
    throw ReportError(fmt::format("gnuplot failed on {} (exit {}): {}", script.string(), code, text.str()));
  std::filesystem::remove(err);
}

}  // namespace rtls::report
