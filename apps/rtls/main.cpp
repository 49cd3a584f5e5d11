// rtls — the uwb-rtls command line: solve, track, eval, crlb, twr, calibrate, simulate, report, serve,
// loadgen, nlos, history, bench, demo.
#include <exception>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"

namespace rtls::cli {
int& exit_code() {
  static int code = 0;
  return code;
}
}  // namespace rtls::cli

int main(int argc, char** argv) {
  CLI::App app{"rtls — ultra-wideband real-time locating system (uwb-rtls)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "uwb-rtls 0.1.0");
  rtls::cli::register_solve(app);
  rtls::cli::register_eval(app);
  rtls::cli::register_crlb(app);
  rtls::cli::register_bench(app);
  rtls::cli::register_demo(app);
  rtls::cli::register_twr(app);
  rtls::cli::register_assemble(app);
  rtls::cli::register_track(app);
  rtls::cli::register_calibrate(app);
  rtls::cli::register_simulate(app);
  rtls::cli::register_report(app);
  rtls::cli::register_serve(app);
  rtls::cli::register_loadgen(app);
  rtls::cli::register_nlos(app);
  rtls::cli::register_history(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const rtls::io::ReadError& e) {
    // Usually printed already where it was reported, with the other issues of the file.
    if (!rtls::cli::issue_printed(e.issue())) std::cerr << "rtls: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rtls: error: " << e.what() << "\n";
    return 2;
  }
  return rtls::cli::exit_code();
}
