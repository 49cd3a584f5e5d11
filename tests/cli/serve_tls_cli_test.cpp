// `rtls serve --tls-cert --tls-key --read-token-file` end to end: the real binary serves HTTPS only,
// says so in its start-up lines (with every input and output, and no token), takes the read token
// for reads and refuses it for writes; a key of another certificate stops the start naming the file.
#include <gtest/gtest.h>

#include <fstream>

#include "cli/serve_security_support.hpp"
#include "support/https_test_client.hpp"
#include "support/test_tls.hpp"

namespace rtls::test {
namespace {

using namespace rtls::test::security;

TEST(ServeTlsCli, HttpsWithWriteAndReadTokensFromFiles) {
  const auto dir = scratch_dir("serve-tls-cli");
  const auto cert = make_test_certificate(dir, "server");
  std::ofstream(dir / "write.token") << "w-0123456789\n";
  std::ofstream(dir / "read.token") << "r-9876543210\n";
  ServeProcessOptions o;
  o.capture_stderr = true;
  auto server =
      start(config_file("tls-cli", site_config()),
            {"--token-file", (dir / "write.token").string(), "--read-token-file",
             (dir / "read.token").string(), "--tls-cert", cert.cert.string(), "--tls-key", cert.key.string()},
            o);
  ASSERT_NE(server->port(), 0) << server->output();
  const auto port = server->port();
  const std::string& out = server->output();
  EXPECT_NE(out.find("listening on https://"), std::string::npos) << out;
  EXPECT_NE(out.find("inputs: HTTP POST /api/ingest"), std::string::npos) << out;
  EXPECT_NE(out.find("access: write and read tokens, TLS"), std::string::npos) << out;
  EXPECT_EQ(out.find("w-0123456789"), std::string::npos) << "a token in the log";
  EXPECT_EQ(out.find("r-9876543210"), std::string::npos) << "a token in the log";

  const Headers read{{"Authorization", "Bearer r-9876543210"}};
  const Headers write{{"Authorization", "Bearer w-0123456789"}};
  EXPECT_EQ(https_request(port, cert.cert, "POST", "/api/ingest", epoch_line("T1", 1000.0), write).status,
            200);
  EXPECT_EQ(https_request(port, cert.cert, "POST", "/api/ingest", epoch_line("T1", 1001.0), read).status,
            403);
  EXPECT_EQ(https_request(port, cert.cert, "GET", "/api/tags", "", read).status, 200);
  EXPECT_EQ(https_request(port, cert.cert, "GET", "/api/tags").status, 401);
  EXPECT_EQ(get(port, "/api/tags").status, 0) << "plain HTTP answered on the TLS port";
  EXPECT_EQ(server->terminate(), 0);
}

TEST(ServeTlsCli, AKeyOfAnotherCertificateStopsTheStart) {
  const auto dir = scratch_dir("serve-tls-cli-bad");
  const auto a = make_test_certificate(dir, "a");
  const auto b = make_test_certificate(dir, "b");
  ServeProcessOptions o;
  o.capture_stderr = true;
  auto server = start(config_file("tls-cli-bad", site_config()),
                      {"--tls-cert", a.cert.string(), "--tls-key", b.key.string()}, o);
  EXPECT_EQ(server->port(), 0) << server->output();
  EXPECT_NE(server->output().find("does not belong to the certificate"), std::string::npos)
      << server->output();
  auto half = start(config_file("tls-cli-half", site_config()), {"--tls-cert", a.cert.string()}, o);
  EXPECT_EQ(half->port(), 0);
  EXPECT_NE(half->output().find("--tls-cert and --tls-key together"), std::string::npos) << half->output();
}

}  // namespace
}  // namespace rtls::test
