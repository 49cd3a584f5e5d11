#include "rtls/serve/access.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <stdexcept>

namespace rtls::serve {

const char* access_name(Access a) {
  switch (a) {
    case Access::kNone:
      return "none";
    case Access::kRead:
      return "read";
    case Access::kWrite:
      return "write";
  }
  return "none";
}

TokenCheck::TokenCheck(std::string_view write_token, std::string_view read_token) {
  if (!read_token.empty() && write_token.empty())
    throw std::invalid_argument(
        "a read token needs a write token too (server.token): without one, writes would be open to all");
  if (!read_token.empty() && read_token == write_token)
    throw std::invalid_argument("the read token equals the write token: it would allow writes");
  has_write_ = !write_token.empty();
  has_read_ = !read_token.empty();
  if (has_write_) write_ = digest(write_token);
  if (has_read_) read_ = digest(read_token);
}

TokenCheck::Digest TokenCheck::digest(std::string_view text) {
  Digest d{};
  unsigned int n = 0;
  if (EVP_Digest(text.data(), text.size(), d.data(), &n, EVP_sha256(), nullptr) != 1 || n != d.size())
    throw std::runtime_error("SHA-256 failed (OpenSSL)");
  return d;
}

Access TokenCheck::access_of(std::string_view given) const {
  if (!has_write_) return Access::kWrite;
  if (given.empty()) return Access::kNone;
  const Digest g = digest(given);
  // Both comparisons always run; the results are combined without a branch on the first.
  const bool write = CRYPTO_memcmp(g.data(), write_.data(), g.size()) == 0;
  const bool read = CRYPTO_memcmp(g.data(), read_.data(), g.size()) == 0 && has_read_;
  return write ? Access::kWrite : read ? Access::kRead : Access::kNone;
}

}  // namespace rtls::serve
