// Self-signed certificates for the TLS tests, made with OpenSSL at run time (no key in the repo).
#pragma once

#include <filesystem>
#include <string>

namespace rtls::test {

struct TestCertificate {
  std::filesystem::path cert, key;  ///< PEM files
};

/// An EC P-256 key and a self-signed certificate for `common_name` (also its DNS subjectAltName),
/// valid for a day, written as dir/name.crt and dir/name.key.
TestCertificate make_test_certificate(const std::filesystem::path& dir, const std::string& name,
                                      const std::string& common_name = "localhost");

}  // namespace rtls::test
