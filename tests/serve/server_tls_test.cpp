// TLS and the two tokens on the real server over real sockets: HTTPS and WSS with a verified
// certificate, plain HTTP refused on the TLS port, the read token may look but not change, a token
// in the URL is ignored, and bad TLS files stop the start with the file named.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "rtls/serve/access.hpp"
#include "rtls/serve/config.hpp"
#include "rtls/serve/server.hpp"
#include "rtls/serve/wire.hpp"
#include "serve/lab_site.hpp"
#include "support/https_test_client.hpp"
#include "support/test_support.hpp"
#include "support/test_tls.hpp"

namespace rtls::serve {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

ServerConfig tls_config(const test::TestCertificate& cert) {
  ServerConfig c = test::lab_config(1);
  c.token = "write-s3cret";
  c.read_token = "read-s3cret";
  c.tls = {cert.cert, cert.key};
  return c;
}

using Headers = std::vector<std::pair<std::string, std::string>>;
const Headers kWrite{{"Authorization", "Bearer write-s3cret"}};
const Headers kRead{{"Authorization", "Bearer read-s3cret"}};

TEST(TokenCheck, GivesEachTokenItsAccessAndNothingToNearMisses) {
  const TokenCheck open;
  EXPECT_TRUE(open.open());
  EXPECT_EQ(open.access_of(""), Access::kWrite);
  EXPECT_EQ(open.access_of("anything"), Access::kWrite);

  const TokenCheck t("w-token", "r-token");
  EXPECT_FALSE(t.open());
  EXPECT_EQ(t.access_of("w-token"), Access::kWrite);
  EXPECT_EQ(t.access_of("r-token"), Access::kRead);
  for (const char* miss : {"", "w-toke", "w-token ", "W-token", "r-tokenw-token", "r"})
    EXPECT_EQ(t.access_of(miss), Access::kNone) << miss;
  EXPECT_EQ(t.access_of(std::string(1 << 16, 'w')), Access::kNone);

  const TokenCheck write_only("w", "");
  EXPECT_EQ(write_only.access_of("w"), Access::kWrite);
  EXPECT_EQ(write_only.access_of(""), Access::kNone);  // an empty read token is no token, not a match
  EXPECT_THROW(TokenCheck("", "r"), std::invalid_argument);
  EXPECT_THROW(TokenCheck("same", "same"), std::invalid_argument);
  EXPECT_STREQ(access_name(Access::kRead), "read");
}

TEST(ServerTls, HttpsAndWssWithAVerifiedCertificateAndTwoTokens) {
  const auto dir = test::scratch_dir("server-tls");
  const auto cert = test::make_test_certificate(dir, "server");
  Server server(tls_config(cert));
  server.start();
  const unsigned short port = server.http_port();

  // Read token: may look, not change; HSTS on every answer.
  auto health = test::https_request(port, cert.cert, "GET", "/api/health", "", kRead);
  ASSERT_TRUE(health.handshake);
  EXPECT_EQ(health.status, 200) << health.body;
  EXPECT_NE(health.hsts.find("max-age="), std::string::npos);
  auto refused =
      test::https_request(port, cert.cert, "POST", "/api/ingest", test::lab_line("T", 1, {3, 4, 1}), kRead);
  EXPECT_EQ(refused.status, 403) << refused.body;
  EXPECT_NE(refused.body.find("write token"), std::string::npos) << refused.body;
  EXPECT_EQ(test::https_request(port, cert.cert, "GET", "/api/tags").status, 401);

  // WSS: the read token in the subscribe message is enough to receive fixes.
  test::WssClient ws(port, cert.cert);
  ASSERT_TRUE(ws.connected());
  ASSERT_TRUE(ws.send(R"({"subscribe": ["T"], "token": "read-s3cret"})"));
  std::this_thread::sleep_for(100ms);
  auto posted =
      test::https_request(port, cert.cert, "POST", "/api/ingest", test::lab_line("T", 2, {3, 4, 1}), kWrite);
  ASSERT_EQ(posted.status, 200) << posted.body;
  const auto fix = ws.read(5000ms);
  ASSERT_TRUE(fix);
  const json f = json::parse(*fix);
  EXPECT_EQ(f["id"], "T");
  EXPECT_NEAR(f["x"].get<double>(), 3.0, 1e-3);

  const auto tags = test::https_request(port, cert.cert, "GET", "/api/tags", "", kRead);
  ASSERT_EQ(tags.status, 200);
  EXPECT_EQ(json::parse(tags.body).size(), 1u);

  // Plain HTTP on the TLS port gets no HTTP answer, and is counted.
  EXPECT_EQ(test::http_get(port, "/api/health").status, 0);
  // A client that does not trust the certificate (another CA) or asks for another name fails too.
  const auto other = test::make_test_certificate(dir, "other");
  EXPECT_FALSE(test::https_request(port, other.cert, "GET", "/").handshake);
  EXPECT_FALSE(test::https_request(port, cert.cert, "GET", "/", "", {}, "rtls.example").handshake);
  std::this_thread::sleep_for(200ms);
  const json h = json::parse(test::https_request(port, cert.cert, "GET", "/api/health", "", kWrite).body);
  EXPECT_GE(h["counters"]["http"]["tls_failures"].get<int>(), 1);
  EXPECT_EQ(h["counters"]["http"]["forbidden"], 1);
  EXPECT_GE(h["counters"]["http"]["unauthorised"].get<int>(), 1);
  // The view's files still need no token.
  EXPECT_EQ(test::https_request(port, cert.cert, "GET", "/").status, 200);
  server.stop();
}

TEST(ServerTls, ATokenInTheUrlIsIgnoredAndTheAnswerSaysWhere) {
  ServerConfig c = tls_config({});
  c.tls = {};
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();
  const auto r = test::http_get(port, "/api/tags?token=write-s3cret");
  EXPECT_EQ(r.status, 401);
  EXPECT_NE(r.body.find("token in the URL is ignored"), std::string::npos) << r.body;
  EXPECT_EQ(test::http_request(port, "GET", "/api/tags", "", kRead).status, 200);
  EXPECT_EQ(test::http_request(port, "DELETE", "/api/tags/T", "", kRead).status, 403);
  // On /ws too: the URL's token does not authorise the subscription.
  test::WsClient ws(port, "/ws?token=write-s3cret");
  ASSERT_TRUE(ws.send(R"({"subscribe": "*"})"));
  const auto m = ws.read(2000ms);
  ASSERT_TRUE(m);
  EXPECT_EQ(json::parse(*m)["type"], "error");
  server.stop();
}

TEST(ServerTls, BadTlsFilesAndTokensStopTheStartNamingTheProblem) {
  const auto dir = test::scratch_dir("server-tls-bad");
  const auto a = test::make_test_certificate(dir, "a");
  const auto b = test::make_test_certificate(dir, "b");
  const auto expect = [](ServerConfig c, const std::string& needle) {
    try {
      Server s(std::move(c));
      ADD_FAILURE() << "started; expected an error with: " << needle;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  ServerConfig c = tls_config(a);
  c.tls.key = b.key;
  expect(c, "does not belong");
  c.tls.cert = dir / "missing.crt";
  expect(c, "missing.crt");
  std::ofstream(dir / "junk.crt") << "not a certificate\n";
  c.tls = {dir / "junk.crt", a.key};
  expect(c, "junk.crt");
  c = tls_config(a);
  c.token.clear();
  expect(c, "read token needs a write token");
}

TEST(ServerTls, ConfigReadsTlsAndTheReadTokenAndRefusesBadCombinations) {
  const auto dir = test::scratch_dir("server-tls-config");
  std::ofstream(dir / "read.token") << "r34d\n";
  const std::string anchors = "anchors: [{id: A, position: [0, 0, 0]}]\n";
  ServerConfig c = parse_config(anchors +
                                    "server: {token: w, read_token_file: read.token, "
                                    "tls: {cert: s.crt, key: keys/s.key}}\n",
                                "site.yaml", dir);
  EXPECT_EQ(c.token, "w");
  EXPECT_EQ(c.read_token, "r34d");
  EXPECT_EQ(c.tls.cert, dir / "s.crt");
  EXPECT_EQ(c.tls.key, dir / "keys/s.key");
  const auto error_of = [&](const std::string& server) {
    try {
      parse_config(anchors + server, "site.yaml", dir);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("server: {read_token: r}\n").find("server.read_token: a read token needs a write token"),
            std::string::npos)
      << error_of("server: {read_token: r}\n");
  EXPECT_NE(error_of("server: {token: x, read_token: x}\n").find("equals the write token"),
            std::string::npos);
  EXPECT_NE(error_of("server: {token: x, tls: {cert: a}}\n").find("server.tls.key"), std::string::npos);
  EXPECT_NE(error_of("server: {token: x, tls: {cert: a, key: b, pass: c}}\n").find("server.tls.pass"),
            std::string::npos);
}

}  // namespace
}  // namespace rtls::serve
