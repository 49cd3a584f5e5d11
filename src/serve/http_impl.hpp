// The listener's state that its sessions share (internal to http_server.cpp and the session headers).
#pragma once

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <memory>
#include <mutex>
#include <string>

#include "rtls/serve/access.hpp"
#include "rtls/serve/http_server.hpp"

namespace rtls::serve {

struct HttpServer::Impl : std::enable_shared_from_this<HttpServer::Impl> {
  Impl(boost::asio::io_context& io_, const boost::asio::ip::tcp::endpoint& ep, const HttpOptions& o,
       HttpHandler h, WsHub& hub_);
  void accept();
  HttpResponse route(const HttpRequest& req);
  HttpResponse static_file(const std::string& path);
  void note_error(std::string text);

  boost::asio::io_context& io;
  boost::asio::ip::tcp::acceptor acceptor;
  boost::asio::steady_timer accept_timer;
  HttpOptions options;
  TokenCheck tokens;
  std::shared_ptr<boost::asio::ssl::context> tls;  ///< null = plain HTTP
  HttpHandler api;
  WsHub& hub;
  HttpCounters counters;
  std::atomic<bool> stopped{false};
  std::atomic<size_t> open_sessions{0};
  mutable std::mutex error_mutex;
  std::string last_error;
};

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

// One connection each (http_session_plain.cpp, http_session_tls.cpp): the two instantiations of
// HttpSession are the heaviest code of the server, compiled in two units that build in parallel.
void start_plain_session(const std::shared_ptr<HttpServer::Impl>& server,
                         boost::asio::ip::tcp::socket socket);
void start_tls_session(const std::shared_ptr<HttpServer::Impl>& server, boost::asio::ip::tcp::socket socket);

}  // namespace rtls::serve
