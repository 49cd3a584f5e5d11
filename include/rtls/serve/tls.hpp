// TLS for HTTP and WebSocket (https://, wss://): a PEM certificate chain and its private key. When
// set, the listener speaks TLS 1.2 or newer only; a plain-HTTP client is refused at the handshake
// (counted in http.tls_failures).
#pragma once

#include <filesystem>

namespace rtls::serve {

struct TlsFiles {
  std::filesystem::path cert;  ///< PEM: the server certificate, then any intermediates
  std::filesystem::path key;   ///< PEM: its private key (not encrypted)
  bool enabled() const { return !cert.empty(); }
};

/// Loads both files into a throwaway context: std::runtime_error naming the file and OpenSSL's
/// reason (missing, not PEM, key does not match the certificate). The server calls it at start.
void check_tls_files(const TlsFiles& files);

}  // namespace rtls::serve
