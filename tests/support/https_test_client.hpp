// HTTPS and WSS clients for the TLS tests: they verify the server's certificate against the test CA
// (the self-signed certificate itself) and its name, as a browser would.
#pragma once

#include <filesystem>

#include "support/http_test_client.hpp"

namespace rtls::test {

struct HttpsResult : HttpResult {
  bool handshake = false;  ///< the TLS handshake (with certificate verification) succeeded
  std::string hsts;        ///< Strict-Transport-Security header
};

HttpsResult https_request(unsigned short port, const std::filesystem::path& ca, const std::string& method,
                          const std::string& target, const std::string& body = "",
                          const Headers& headers = {}, const std::string& host = "localhost");

class WssClient : public WsHandle {
 public:
  WssClient(unsigned short port, const std::filesystem::path& ca, const std::string& host = "localhost");
};

}  // namespace rtls::test
