#include <fmt/format.h>
#include <openssl/err.h>

#include <stdexcept>

#include "tls_context.hpp"

namespace rtls::serve {

namespace ssl = boost::asio::ssl;

namespace {

std::string reason(const boost::system::error_code& ec) {
  // Asio's message for an SSL error is OpenSSL's reason string ("no start line", "key values
  // mismatch"), which is what a user needs to fix the file.
  return ec.message();
}

}  // namespace

std::shared_ptr<ssl::context> make_tls_context(const TlsFiles& files) {
  if (files.key.empty()) throw std::runtime_error("TLS: a certificate needs its private key (tls.key)");
  auto ctx = std::make_shared<ssl::context>(ssl::context::tls_server);
  // TLS 1.0 and 1.1 are deprecated (RFC 8996); compression invites CRIME.
  ctx->set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 | ssl::context::no_sslv3 |
                   ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1 | ssl::context::no_compression |
                   ssl::context::single_dh_use);
  boost::system::error_code ec;
  ctx->use_certificate_chain_file(files.cert.string(), ec);
  if (ec) throw std::runtime_error(fmt::format("TLS certificate {}: {}", files.cert.string(), reason(ec)));
  ctx->use_private_key_file(files.key.string(), ssl::context::pem, ec);
  // OpenSSL checks the pair as it loads the key; its "key values mismatch" is worth a plainer word.
  if (ec && reason(ec).find("mismatch") != std::string::npos)
    throw std::runtime_error(fmt::format("TLS key {} does not belong to the certificate {}",
                                         files.key.string(), files.cert.string()));
  if (ec) throw std::runtime_error(fmt::format("TLS key {}: {}", files.key.string(), reason(ec)));
  if (SSL_CTX_check_private_key(ctx->native_handle()) != 1) {
    ERR_clear_error();
    throw std::runtime_error(fmt::format("TLS key {} does not belong to the certificate {}",
                                         files.key.string(), files.cert.string()));
  }
  return ctx;
}

void check_tls_files(const TlsFiles& files) { (void)make_tls_context(files); }

}  // namespace rtls::serve
