// Sub-commands of the `rtls` CLI. Each register_* adds one sub-command whose callback sets the exit code.
#pragma once

#include <CLI/CLI.hpp>

namespace rtls::cli {

/// Exit code of the sub-command that ran.
int& exit_code();

void register_solve(CLI::App& app);
void register_eval(CLI::App& app);
void register_crlb(CLI::App& app);
void register_bench(CLI::App& app);
void register_demo(CLI::App& app);
void register_twr(CLI::App& app);
void register_assemble(CLI::App& app);
void register_track(CLI::App& app);
void register_calibrate(CLI::App& app);
void register_simulate(CLI::App& app);
void register_report(CLI::App& app);
void register_serve(CLI::App& app);
void register_loadgen(CLI::App& app);
void register_nlos(CLI::App& app);
void register_history(CLI::App& app);

}  // namespace rtls::cli
