// HTTP/1.1 and WebSocket on Boost.Beast: one listener, one session per connection, on an
// io_context the caller runs. Requests are parsed with header and body limits (413 beyond them),
// routed to `/ws` (WebSocket upgrade), `/api/…` and `/metrics` (the handler) or static files of the
// web root. A malformed request is answered 400 and counted; nothing a client sends can crash it.
// With TlsFiles set the same listener speaks only HTTPS and WSS. Tokens come in the Authorization
// header (REST) or in the subscribe message (WebSocket), never in the URL: URLs end up in logs,
// proxies and browser history.
#pragma once

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "rtls/serve/access.hpp"
#include "rtls/serve/tls.hpp"
#include "rtls/serve/url.hpp"
#include "rtls/serve/ws_hub.hpp"

namespace rtls::serve {

struct HttpRequest {
  std::string method;  ///< "GET", "POST", ...
  std::string path;    ///< without the query
  std::string query;   ///< after '?', undecoded
  std::string body;
  Access access = Access::kNone;  ///< what the request's Bearer token allows (kWrite without tokens)
  bool token_in_url = false;      ///< a ?token= was given (ignored; the 401 says where it belongs)
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

struct HttpOptions {
  size_t max_request_bytes = 1 << 20;
  std::string token;           ///< write token; empty = no authentication
  std::string read_token;      ///< read-only token; needs `token`
  TlsFiles tls;                ///< empty = plain HTTP
  WsHub* omlox_hub = nullptr;  ///< subscribers of /v2/ws/socket (omlox); null = that path is 404
  bool georeferenced = false;  ///< omlox subscriptions may ask for crs EPSG:4326
  std::filesystem::path web_root;
  size_t max_subscriptions = 1000;  ///< tag ids one WebSocket connection may subscribe to
  size_t max_connections = 1000;    ///< open HTTP + WebSocket connections; newer ones are closed
};

struct HttpCounters {
  std::atomic<uint64_t> requests{0}, bad_requests{0}, too_large{0}, unauthorised{0}, not_found{0};
  std::atomic<uint64_t> ws_connections{0}, ws_rejected{0};
  std::atomic<uint64_t> handler_errors{0};       ///< requests whose handler threw (answered 500)
  std::atomic<uint64_t> accept_errors{0};        ///< failed accepts (out of descriptors, ...)
  std::atomic<uint64_t> limit_subscriptions{0};  ///< subscriptions refused: max_subscriptions
  std::atomic<uint64_t> connections_refused{0};  ///< connections closed at once: max_connections
  std::atomic<uint64_t> forbidden{0};            ///< writes with the read token (403)
  std::atomic<uint64_t> tls_failures{0};         ///< failed TLS handshakes (plain HTTP on a TLS port, ...)
};

using HttpHandler = std::function<HttpResponse(const HttpRequest&)>;

class HttpServer {
 public:
  /// Binds and listens at once (std::system_error if the address is taken); port 0 = ephemeral.
  /// std::runtime_error if the TLS files cannot be loaded, std::invalid_argument for bad tokens.
  HttpServer(boost::asio::io_context& io, const boost::asio::ip::tcp::endpoint& endpoint,
             const HttpOptions& options, HttpHandler api, WsHub& hub);
  ~HttpServer();
  unsigned short port() const;
  const HttpCounters& counters() const;
  std::string last_error() const;  ///< the latest handler exception, "" if none
  void stop();

  struct Impl;  ///< the sessions' view of the server (http_server.cpp)

 private:
  std::shared_ptr<Impl> impl_;
};

/// {"error": message} with the message escaped so that it is always valid JSON.
std::string error_body(std::string_view message);

}  // namespace rtls::serve
