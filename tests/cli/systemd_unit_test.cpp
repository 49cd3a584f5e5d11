// contrib/systemd/rtls.service against the built binary: every flag its ExecStart passes must be a
// flag of `rtls serve` (a renamed option would otherwise only show when the service fails to start),
// the sandboxing must stay in place, and systemd's own checker must accept it where it is installed.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "cli/cli_support.hpp"

namespace rtls::test {
namespace {

std::filesystem::path unit_path() { return source_dir() / "contrib" / "systemd" / "rtls.service"; }

// Unit lines with continuations joined and comments dropped.
std::vector<std::string> unit_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string joined;
  for (std::string line; std::getline(in, line);) {
    if (joined.empty() && (line.starts_with('#') || line.starts_with(';'))) continue;
    if (line.ends_with('\\')) {
      joined += line.substr(0, line.size() - 1) + ' ';
      continue;
    }
    out.push_back(joined + line);
    joined.clear();
  }
  return out;
}

std::vector<std::string> values_of(const std::string& key) {
  std::vector<std::string> out;
  for (const auto& line : unit_lines(slurp(unit_path())))
    if (line.starts_with(key + "=")) out.push_back(line.substr(key.size() + 1));
  return out;
}

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

bool have(const std::string& program) {
  return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

TEST(SystemdUnit, ExecStartUsesOnlyFlagsRtlsServeHas) {
  const auto exec = values_of("ExecStart");
  ASSERT_EQ(exec.size(), 1u);
  const auto argv = words(exec[0]);
  ASSERT_GE(argv.size(), 2u);
  EXPECT_EQ(argv[0], "/usr/local/bin/rtls");
  ASSERT_EQ(argv[1], "serve");
  const auto help = run_rtls("serve --help", "systemd-help");
  ASSERT_EQ(help.exit_code, 0) << help.err;
  std::vector<std::string> flags;
  for (size_t i = 2; i < argv.size(); ++i) {
    if (!argv[i].starts_with("--")) continue;
    const std::string flag = argv[i].substr(0, argv[i].find('='));
    flags.push_back(flag);
    const std::regex listed("(^|[\\s,])" + flag + "([\\s,=]|$)");
    EXPECT_TRUE(std::regex_search(help.out, listed)) << flag << " is not an option of rtls serve:\n"
                                                     << help.out;
  }
  // What the README promises the unit does: its site, the token from a credential, the state directory.
  EXPECT_EQ(flags, (std::vector<std::string>{"--config", "--token-file", "--history"}));
  EXPECT_NE(exec[0].find("--token-file %d/token"), std::string::npos) << exec[0];
  EXPECT_NE(exec[0].find("--history %S/rtls/"), std::string::npos) << exec[0];
  EXPECT_EQ(values_of("LoadCredential"), std::vector<std::string>{"token:/etc/rtls/token"});
  EXPECT_EQ(values_of("StateDirectory"), std::vector<std::string>{"rtls"});
}

TEST(SystemdUnit, KeepsItsSandbox) {
  const std::vector<std::pair<std::string, std::string>> required = {
      {"DynamicUser", "yes"},
      {"NoNewPrivileges", "yes"},
      {"CapabilityBoundingSet", ""},
      {"ProtectSystem", "strict"},
      {"ProtectHome", "yes"},
      {"PrivateTmp", "yes"},
      {"PrivateDevices", "yes"},
      {"RestrictAddressFamilies", "AF_INET AF_INET6 AF_UNIX"},
      {"MemoryDenyWriteExecute", "yes"},
      {"SystemCallFilter", "@system-service"},
  };
  for (const auto& [key, value] : required) {
    const auto got = values_of(key);
    EXPECT_NE(std::find(got.begin(), got.end(), value), got.end()) << key << "=" << value << " is missing";
  }
}

// systemd's checker on a copy whose ExecStart is the built binary (verify insists that it exists).
TEST(SystemdUnit, SystemdAnalyzeAcceptsIt) {
  if (!have("systemd-analyze")) GTEST_SKIP() << "no systemd-analyze";
  const auto dir = scratch_dir("systemd-unit");
  std::string text = slurp(unit_path());
  const std::string installed = "/usr/local/bin/rtls";
  text.replace(text.find(installed), installed.size(), (binary_dir() / "bin" / "rtls").string());
  std::ofstream(dir / "rtls.service") << text;
  const auto log = dir / "verify.log";
  const std::string unit = (dir / "rtls.service").string();
  EXPECT_EQ(std::system(("systemd-analyze verify " + unit + " >" + log.string() + " 2>&1").c_str()), 0)
      << slurp(log);
  EXPECT_EQ(slurp(log), "");  // a warning (an unknown key, a bad value) fails too
  // The exposure score of `systemd-analyze security`, 0 (locked down) … 10, this unit's about 1.4; the
  // threshold is in tenths: above 2.0 fails.
  EXPECT_EQ(std::system(("systemd-analyze security --offline=true --threshold=20 " + unit + " >" +
                         log.string() + " 2>&1")
                            .c_str()),
            0)
      << slurp(log);
}

}  // namespace
}  // namespace rtls::test
