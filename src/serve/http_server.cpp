#include "rtls/serve/http_server.hpp"

#include <fmt/format.h>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <mutex>
#include <optional>
#include <set>

#include "rtls/serve/static_files.hpp"
#include "rtls/serve/text.hpp"
#include "rtls/serve/url.hpp"
#include "rtls/serve/ws_subscription.hpp"

namespace rtls::serve {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

bool token_ok(const std::string& expected, const std::string& given) {
  if (expected.empty()) return true;
  if (given.size() != expected.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < given.size(); ++i) diff |= static_cast<unsigned char>(given[i] ^ expected[i]);
  return diff == 0;
}

namespace {

std::string bearer_token(const http::request<http::string_body>& req, const std::string& query) {
  const auto it = req.find(http::field::authorization);
  if (it != req.end()) {
    const std::string_view v(it->value().data(), it->value().size());
    if (v.starts_with("Bearer ")) return std::string(v.substr(7));
  }
  return query_param(query, "token");
}

}  // namespace

struct HttpServer::Impl : std::enable_shared_from_this<HttpServer::Impl> {
  Impl(net::io_context& io_, const tcp::endpoint& ep, const HttpOptions& o, HttpHandler h, WsHub& hub_)
      : io(io_),
        acceptor(net::make_strand(io_)),
        accept_timer(acceptor.get_executor()),
        options(o),
        api(std::move(h)),
        hub(hub_) {
    acceptor.open(ep.protocol());
    acceptor.set_option(net::socket_base::reuse_address(true));
    acceptor.bind(ep);
    acceptor.listen(net::socket_base::max_listen_connections);
  }
  void accept();
  HttpResponse route(const HttpRequest& req);
  HttpResponse static_file(const std::string& path);

  net::io_context& io;
  tcp::acceptor acceptor;
  net::steady_timer accept_timer;
  HttpOptions options;
  HttpHandler api;
  WsHub& hub;
  HttpCounters counters;
  std::atomic<bool> stopped{false};
  std::atomic<size_t> open_sessions{0};
  mutable std::mutex error_mutex;
  std::string last_error;
  void note_error(std::string text);
};

namespace {

// Counts a connection for max_connections while it lives (HTTP and WebSocket alike).
class SessionSlot {
 public:
  explicit SessionSlot(HttpServer::Impl& server) : open_(server.open_sessions) { open_.fetch_add(1); }
  ~SessionSlot() { open_.fetch_sub(1); }
  SessionSlot(const SessionSlot&) = delete;
  SessionSlot& operator=(const SessionSlot&) = delete;

 private:
  std::atomic<size_t>& open_;
};

// One WebSocket client: a subscription (set of tags or all) and a bounded outbound queue.
class WsSession final : public WsSubscriber, public std::enable_shared_from_this<WsSession> {
 public:
  static constexpr size_t kMaxQueue = 4096;

  WsSession(tcp::socket&& socket, std::shared_ptr<HttpServer::Impl> server, bool authorised)
      : ws_(std::move(socket)), server_(std::move(server)), slot_(*server_), authorised_(authorised) {}

  void run(http::request<http::string_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(64 * 1024);
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::on_accept, shared_from_this()));
  }

  bool wants(std::string_view tag) const override {
    std::lock_guard lock(mutex_);
    if (!subscribed_) return false;
    return all_ || tag.empty() || tags_.count(std::string(tag)) > 0;
  }

  void deliver(const std::shared_ptr<const std::string>& message) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), message] {
      if (self->queue_.size() >= kMaxQueue) {
        self->server_->hub.dropped.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      self->queue_.push_back(message);
      if (self->queue_.size() == 1) self->write_next();
    });
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return;
    server_->counters.ws_connections.fetch_add(1, std::memory_order_relaxed);
    server_->hub.add(shared_from_this());
    read();
  }

  void read() { ws_.async_read(buffer_, beast::bind_front_handler(&WsSession::on_read, shared_from_this())); }

  void on_read(beast::error_code ec, size_t) {
    if (ec) return;  // closed, timed out or a protocol error: the session ends, the hub prunes it
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    handle(text);
    read();
  }

  void reply_error(const std::string& message) {
    std::string out = "{\"type\":\"error\",\"message\":";
    append_json_string(out, message);
    out += '}';
    deliver(std::make_shared<const std::string>(std::move(out)));
  }

  void handle(const std::string& text) {
    auto& c = server_->counters;
    const size_t limit = server_->options.max_subscriptions;
    SubscribeParse p = parse_subscribe(text, limit);
    if (!p.ok) {
      c.ws_rejected.fetch_add(1, std::memory_order_relaxed);
      if (p.too_many) c.limit_subscriptions.fetch_add(1, std::memory_order_relaxed);
      return reply_error(p.error);
    }
    const bool ok = authorised_ || (p.has_token && token_ok(server_->options.token, p.token));
    if (!ok) {
      c.unauthorised.fetch_add(1, std::memory_order_relaxed);
      return reply_error("unauthorised: a token is required (?token= on /ws or \"token\" in the message)");
    }
    std::unique_lock lock(mutex_);
    if (p.all) {
      all_ = true;
    } else {
      size_t fresh = 0;
      for (const auto& t : p.tags) fresh += tags_.count(t) == 0 ? 1 : 0;
      if (tags_.size() + fresh > limit) {
        lock.unlock();
        c.ws_rejected.fetch_add(1, std::memory_order_relaxed);
        c.limit_subscriptions.fetch_add(1, std::memory_order_relaxed);
        return reply_error(fmt::format("subscribe: at most {} tag ids per connection ({} already); use \"*\"",
                                       limit, tags_.size()));
      }
      for (auto& t : p.tags) tags_.insert(std::move(t));
    }
    subscribed_ = true;
  }

  void write_next() {
    ws_.text(true);
    ws_.async_write(net::buffer(*queue_.front()),
                    beast::bind_front_handler(&WsSession::on_write, shared_from_this()));
  }

  void on_write(beast::error_code ec, size_t) {
    if (ec) {
      queue_.clear();
      return;
    }
    server_->hub.sent.fetch_add(1, std::memory_order_relaxed);
    queue_.pop_front();
    if (!queue_.empty()) write_next();
  }

  websocket::stream<beast::tcp_stream> ws_;
  std::shared_ptr<HttpServer::Impl> server_;
  SessionSlot slot_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  mutable std::mutex mutex_;
  std::set<std::string> tags_;
  bool all_ = false, subscribed_ = false;
  bool authorised_;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<HttpServer::Impl> server)
      : stream_(std::move(socket)), server_(std::move(server)), slot_(*server_) {}

  void run() {
    net::dispatch(stream_.get_executor(), beast::bind_front_handler(&HttpSession::read, shared_from_this()));
  }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(server_->options.max_request_bytes);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, size_t) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == net::error::operation_aborted || ec == net::error::connection_reset || ec == net::error::eof)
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
    http::request<http::string_body> req = parser_->release();
    const std::string target(req.target());
    const size_t q = target.find('?');
    HttpRequest r;
    r.method = std::string(req.method_string());
    r.path = target.substr(0, q);
    r.query = q == std::string::npos ? "" : target.substr(q + 1);
    r.authorised = token_ok(server_->options.token, bearer_token(req, r.query));
    if (websocket::is_upgrade(req)) {
      if (r.path != "/ws") return send_error(http::status::not_found, "WebSocket is at /ws", false);
      std::make_shared<WsSession>(stream_.release_socket(), server_, r.authorised)->run(std::move(req));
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
    auto res =
        std::make_shared<http::response<http::string_body>>(static_cast<http::status>(r.status), version);
    res->set(http::field::server, "uwb-rtls");
    res->set(http::field::content_type, r.content_type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->keep_alive(keep_alive);
    if (head) {
      // HEAD: the length of what GET would send, and no body (a body here would be read by a
      // keep-alive client as the start of the next response).
      res->content_length(r.body.size());
    } else {
      res->body() = r.body;
      res->prepare_payload();
    }
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, size_t) {
      if (ec || !res->keep_alive()) return self->close();
      self->read();
    });
  }

  void send_error(http::status status, const std::string& message, bool keep_alive) {
    respond({static_cast<int>(status), "application/json", error_body(message)}, 11, keep_alive);
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  std::shared_ptr<HttpServer::Impl> server_;
  SessionSlot slot_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

}  // namespace

void HttpServer::Impl::accept() {
  acceptor.async_accept(net::make_strand(io),
                        [self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
                          if (self->stopped) return;
                          if (!ec) {
                            // Beyond max_connections the newcomer is closed at once: each open connection
                            // costs memory and a descriptor, and the ones already there keep working.
                            if (self->open_sessions.load() >= self->options.max_connections) {
                              self->counters.connections_refused.fetch_add(1, std::memory_order_relaxed);
                              beast::error_code ignored;
                              socket.close(ignored);
                            } else {
                              std::make_shared<HttpSession>(std::move(socket), self)->run();
                            }
                            return self->accept();
                          }
                          // EMFILE / ENFILE / ENOBUFS leave the connection in the backlog, so accepting again
                          // at once would spin: count it and wait a little for descriptors to come back.
                          self->counters.accept_errors.fetch_add(1, std::memory_order_relaxed);
                          self->accept_timer.expires_after(std::chrono::milliseconds(50));
                          self->accept_timer.async_wait([self](beast::error_code) {
                            if (!self->stopped) self->accept();
                          });
                        });
}

HttpResponse HttpServer::Impl::static_file(const std::string& path) {
  const StaticLookup found = resolve_static(options.web_root, path);
  std::string body;
  if (found.status != 200 || !read_static(found, body)) {
    counters.not_found.fetch_add(1, std::memory_order_relaxed);
    if (found.status == 400) counters.bad_requests.fetch_add(1, std::memory_order_relaxed);
    return {found.status == 200 ? 404 : found.status, "application/json",
            found.status == 413 ? R"({"error":"file too large"})" : R"({"error":"not found"})"};
  }
  return {200, std::string(content_type_of(found.file)), std::move(body)};
}

HttpResponse HttpServer::Impl::route(const HttpRequest& req) {
  if (req.path.starts_with("/api/") || req.path == "/metrics") {
    HttpResponse r = api(req);
    if (r.status == 401) counters.unauthorised.fetch_add(1, std::memory_order_relaxed);
    if (r.status == 404) counters.not_found.fetch_add(1, std::memory_order_relaxed);
    return r;
  }
  if (req.method != "GET" && req.method != "HEAD")
    return {405, "application/json", R"({"error":"method not allowed"})"};
  return static_file(req.path);
}

void HttpServer::Impl::note_error(std::string text) {
  std::lock_guard lock(error_mutex);
  last_error = std::move(text);
}

HttpServer::HttpServer(net::io_context& io, const tcp::endpoint& endpoint, const HttpOptions& options,
                       HttpHandler api, WsHub& hub)
    : impl_(std::make_shared<Impl>(io, endpoint, options, std::move(api), hub)) {
  impl_->accept();
}

HttpServer::~HttpServer() { stop(); }

void HttpServer::stop() {
  if (impl_->stopped.exchange(true)) return;
  net::post(impl_->acceptor.get_executor(), [impl = impl_] {
    beast::error_code ec;
    impl->acceptor.close(ec);
  });
}

unsigned short HttpServer::port() const { return impl_->acceptor.local_endpoint().port(); }
const HttpCounters& HttpServer::counters() const { return impl_->counters; }
std::string HttpServer::last_error() const {
  std::lock_guard lock(impl_->error_mutex);
  return impl_->last_error;
}

std::string error_body(std::string_view message) {
  std::string out = "{\"error\":";
  append_json_string(out, message);
  out += '}';
  return out;
}

}  // namespace rtls::serve
