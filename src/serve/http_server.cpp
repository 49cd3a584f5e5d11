#include "rtls/serve/http_server.hpp"

#include <fmt/format.h>

#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <stdexcept>

#include "http_impl.hpp"
#include "rtls/serve/static_files.hpp"
#include "rtls/serve/text.hpp"
#include "tls_context.hpp"

namespace rtls::serve {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

HttpServer::Impl::Impl(net::io_context& io_, const tcp::endpoint& ep, const HttpOptions& o, HttpHandler h,
                       WsHub& hub_)
    : io(io_),
      acceptor(net::make_strand(io_)),
      accept_timer(acceptor.get_executor()),
      options(o),
      tokens(o.token, o.read_token),
      tls(o.tls.enabled() ? make_tls_context(o.tls) : nullptr),
      api(std::move(h)),
      hub(hub_) {
  acceptor.open(ep.protocol());
  acceptor.set_option(net::socket_base::reuse_address(true));
  acceptor.bind(ep);
  acceptor.listen(net::socket_base::max_listen_connections);
}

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
                              if (self->tls)
                                start_tls_session(self, std::move(socket));
                              else
                                start_plain_session(self, std::move(socket));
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
  if (req.path.starts_with("/api/") || req.path == "/metrics" || req.path.starts_with("/v2/")) {
    HttpResponse r = api(req);
    if (r.status == 401) counters.unauthorised.fetch_add(1, std::memory_order_relaxed);
    if (r.status == 403) counters.forbidden.fetch_add(1, std::memory_order_relaxed);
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
