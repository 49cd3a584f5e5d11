#include "cli_common.hpp"

#include <stdexcept>

namespace rtls::cli {

io::Diagnostics make_diagnostics(bool strict, int max_printed) {
  io::Diagnostics diag(strict ? io::Policy::kStrict : io::Policy::kLenient);
  auto printed = std::make_shared<int>(0);
  diag.set_listener([printed, max_printed](const io::Issue& issue) {
    if (*printed < max_printed)
      std::cerr << issue.str() << "\n";
    else if (*printed == max_printed)
      std::cerr << "(further issues are counted, not printed)\n";
    ++*printed;
  });
  return diag;
}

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

}  // namespace rtls::cli
