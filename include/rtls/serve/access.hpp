// Who may do what on the HTTP API. The write token (server.token) may change state: ingest, zones,
// tag metadata. The read token (server.read_token) may only look: positions, history, health. With
// no token at all everything is open, which the server allows on loopback only.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace rtls::serve {

enum class Access : uint8_t { kNone, kRead, kWrite };

/// "none", "read" or "write".
const char* access_name(Access a);

class TokenCheck {
 public:
  TokenCheck() = default;
  /// Empty strings are "no such token". A read token without a write token would leave writes open,
  /// and equal tokens would make the read token a write token: both throw std::invalid_argument.
  TokenCheck(std::string_view write_token, std::string_view read_token);

  /// What a request carrying `given` (empty = no token) may do. Both tokens are compared every time,
  /// on SHA-256 digests with CRYPTO_memcmp, so neither the time nor the outcome of one comparison
  /// tells an attacker how much of a guess was right, nor how long the tokens are.
  Access access_of(std::string_view given) const;
  bool open() const { return !has_write_; }
  bool has_read_token() const { return has_read_; }

 private:
  using Digest = std::array<unsigned char, 32>;
  static Digest digest(std::string_view text);
  Digest write_{}, read_{};
  bool has_write_ = false, has_read_ = false;
};

}  // namespace rtls::serve
