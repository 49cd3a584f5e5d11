// One HTTP/1.1 connection: reads requests with limits, routes them and answers, until the client
// closes, times out or upgrades to a WebSocket. Stream is beast::tcp_stream (http://) or
// beast::ssl_stream<beast::tcp_stream> (https://, handshake first).
#pragma once

#include <fmt/format.h>

#include <boost/asio/dispatch.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>

#include "http_impl.hpp"
#include "rtls/serve/text.hpp"
#include "rtls/serve/url.hpp"
#include "ws_session.hpp"

namespace rtls::serve {

template <class Stream>
class HttpSession : public std::enable_shared_from_this<HttpSession<Stream>> {
  static constexpr bool kTls = !std::is_same_v<Stream, boost::beast::tcp_stream>;
  using Request = boost::beast::http::request<boost::beast::http::string_body>;

 public:
  template <class... Args>
  HttpSession(std::shared_ptr<HttpServer::Impl> server, Args&&... stream_args)
      : stream_(std::forward<Args>(stream_args)...), server_(std::move(server)), slot_(*server_) {}

  void run() {
    boost::asio::dispatch(stream_.get_executor(),
                          boost::beast::bind_front_handler(&HttpSession::start, this->shared_from_this()));
  }

 private:
  void start() {
    if constexpr (kTls) {
      boost::beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(10));
      stream_.async_handshake(
          boost::asio::ssl::stream_base::server,
          boost::beast::bind_front_handler(&HttpSession::on_handshake, this->shared_from_this()));
    } else {
      read();
    }
  }

  void on_handshake(boost::beast::error_code ec) {
    if (ec) {
      // A plain-HTTP client, an old TLS version, a client that rejects our certificate: all end here.
      server_->counters.tls_failures.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    read();
  }

  void read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(server_->options.max_request_bytes);
    boost::beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(30));
    boost::beast::http::async_read(
        stream_, buffer_, *parser_,
        boost::beast::bind_front_handler(&HttpSession::on_read, this->shared_from_this()));
  }

  static std::string bearer_token(const Request& req) {
    const auto it = req.find(boost::beast::http::field::authorization);
    if (it == req.end()) return "";
    const std::string_view v(it->value().data(), it->value().size());
    return v.starts_with("Bearer ") ? std::string(v.substr(7)) : "";
  }

  void on_read(boost::beast::error_code ec, size_t) {
    namespace http = boost::beast::http;
    namespace net = boost::asio;
    if (ec == http::error::end_of_stream || ec == boost::beast::error::timeout ||
        ec == net::error::operation_aborted || ec == net::error::connection_reset || ec == net::error::eof ||
        ec == net::ssl::error::stream_truncated)
      return close();
    auto& c = server_->counters;
    if (ec == http::error::body_limit || ec == http::error::header_limit ||
        ec == http::error::buffer_overflow) {
      c.too_large.fetch_add(1, std::memory_order_relaxed);
      return send_error(http::status::payload_too_large, "request too large", false);
    }
    if (ec) {
      c.bad_requests.fetch_add(1, std::memory_order_relaxed);
      return send_error(http::status::bad_request, "malformed request: " + ec.message(), false);
    }
    c.requests.fetch_add(1, std::memory_order_relaxed);
    Request req = parser_->release();
    const std::string target(req.target());
    const size_t q = target.find('?');
    HttpRequest r;
    r.method = std::string(req.method_string());
    r.path = target.substr(0, q);
    r.query = q == std::string::npos ? "" : target.substr(q + 1);
    r.access = server_->tokens.access_of(bearer_token(req));
    r.token_in_url = !query_param(r.query, "token").empty();
    if (boost::beast::websocket::is_upgrade(req)) {
      const bool omlox = r.path == "/v2/ws/socket" && server_->options.omlox_hub != nullptr;
      if (r.path != "/ws" && !omlox)
        return send_error(http::status::not_found,
                          "WebSocket is at /ws (and the omlox hub's at /v2/ws/socket)", false);
      std::make_shared<WsSession<Stream>>(std::move(stream_), server_, r.access, omlox)->run(std::move(req));
      return;
    }
    r.body = std::move(req.body());
    HttpResponse res;
    // Nothing a request does may end the server: a handler that throws is answered 500 and counted.
    try {
      res = server_->route(r);
    } catch (const std::exception& e) {
      c.handler_errors.fetch_add(1, std::memory_order_relaxed);
      server_->note_error(fmt::format("{} {}: {}", r.method, printable(r.path), e.what()));
      res = {500, "application/json", error_body("internal error (counted in http.handler_errors)")};
    } catch (...) {
      c.handler_errors.fetch_add(1, std::memory_order_relaxed);
      res = {500, "application/json", error_body("internal error (counted in http.handler_errors)")};
    }
    respond(res, req.version(), req.keep_alive(), req.method() == http::verb::head);
  }

  void respond(const HttpResponse& r, unsigned version, bool keep_alive, bool head = false) {
    namespace http = boost::beast::http;
    auto res =
        std::make_shared<http::response<http::string_body>>(static_cast<http::status>(r.status), version);
    res->set(http::field::server, "uwb-rtls");
    res->set(http::field::content_type, r.content_type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    if constexpr (kTls) res->set(http::field::strict_transport_security, "max-age=31536000");
    res->keep_alive(keep_alive);
    if (head) {
      // HEAD: the length of what GET would send, and no body (a body here would be read by a
      // keep-alive client as the start of the next response).
      res->content_length(r.body.size());
    } else {
      res->body() = r.body;
      res->prepare_payload();
    }
    http::async_write(stream_, *res,
                      [self = this->shared_from_this(), res](boost::beast::error_code ec, size_t) {
                        if (ec || !res->keep_alive()) return self->close();
                        self->read();
                      });
  }

  void send_error(boost::beast::http::status status, const std::string& message, bool keep_alive) {
    respond({static_cast<int>(status), "application/json", error_body(message)}, 11, keep_alive);
  }

  void close() {
    if constexpr (kTls) {
      boost::beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(5));
      stream_.async_shutdown([self = this->shared_from_this()](boost::beast::error_code) {});
    } else {
      boost::beast::error_code ec;
      stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send, ec);
    }
  }

  Stream stream_;
  std::shared_ptr<HttpServer::Impl> server_;
  SessionSlot slot_;
  boost::beast::flat_buffer buffer_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
};

}  // namespace rtls::serve
