// Runs the built `rtls` binary and captures its output and exit code.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include "support/test_support.hpp"

namespace rtls::test {

struct RunResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline RunResult run_rtls(const std::string& args, const std::string& name = "run") {
  const auto dir = scratch_dir("cli-" + name);
  const auto out = dir / "stdout", err = dir / "stderr";
  const std::string cmd = (binary_dir() / "bin" / "rtls").string() + " " + args + " >" + out.string() +
                          " 2>" + err.string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

inline std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const auto dir = binary_dir() / "test-scratch" / "files";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

}  // namespace rtls::test
