// One WebSocket client: a subscription and a bounded outbound queue. NextLayer is
// beast::tcp_stream (ws://) or beast::ssl_stream<beast::tcp_stream> (wss://). Two protocols:
//  - /ws, ours: {"subscribe": "*" | [tags], "token"} and fix / alert / zone_event messages;
//  - /v2/ws/socket, the omlox™ hub's: wrapper objects {"event": "subscribe", "topic", "params"}
//    answered "subscribed" with a subscription_id, then "message" objects with a payload array.
//    The id is fixed per (topic, crs) (omlox_ws.hpp), so that one rendered message serves every
//    subscriber of the same stream; subscribing twice to the same stream gives the same id.
#pragma once

#include <fmt/format.h>

#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "http_impl.hpp"
#include "omlox_ws.hpp"
#include "rtls/serve/text.hpp"
#include "rtls/serve/ws_subscription.hpp"

namespace rtls::serve {

template <class NextLayer>
class WsSession final : public WsSubscriber, public std::enable_shared_from_this<WsSession<NextLayer>> {
 public:
  static constexpr size_t kMaxQueue = 4096;

  WsSession(NextLayer&& stream, std::shared_ptr<HttpServer::Impl> server, Access access, bool omlox = false)
      : ws_(std::move(stream)), server_(std::move(server)), slot_(*server_), access_(access), omlox_(omlox) {}

  void run(boost::beast::http::request<boost::beast::http::string_body> req) {
    namespace websocket = boost::beast::websocket;
    // The HTTP session's deadline must not cut the WebSocket: it has its own idle timeout and pings.
    boost::beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(boost::beast::role_type::server));
    ws_.read_message_max(64 * 1024);
    ws_.async_accept(req, boost::beast::bind_front_handler(&WsSession::on_accept, this->shared_from_this()));
  }

  bool wants(std::string_view tag) const override {
    std::lock_guard lock(mutex_);
    if (omlox_) return streams_.count(std::string(tag)) > 0;
    if (!subscribed_) return false;
    return all_ || tag.empty() || tags_.count(std::string(tag)) > 0;
  }

  void deliver(const std::shared_ptr<const std::string>& message) override {
    boost::asio::post(ws_.get_executor(), [self = this->shared_from_this(), message] {
      if (self->queue_.size() >= kMaxQueue) {
        self->server_->hub.dropped.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      self->queue_.push_back(message);
      if (self->queue_.size() == 1) self->write_next();
    });
  }

 private:
  void on_accept(boost::beast::error_code ec) {
    if (ec) return;
    server_->counters.ws_connections.fetch_add(1, std::memory_order_relaxed);
    if (omlox_)
      server_->options.omlox_hub->add(this->shared_from_this());
    else
      server_->hub.add(this->shared_from_this());
    read();
  }

  void read() {
    ws_.async_read(buffer_, boost::beast::bind_front_handler(&WsSession::on_read, this->shared_from_this()));
  }

  void on_read(boost::beast::error_code ec, size_t) {
    if (ec) return;  // closed, timed out or a protocol error: the session ends, the hub prunes it
    const std::string text = boost::beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (omlox_)
      handle_omlox(text);
    else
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
    if (p.has_token) access_ = std::max(access_, server_->tokens.access_of(p.token));
    if (access_ == Access::kNone) {
      c.unauthorised.fetch_add(1, std::memory_order_relaxed);
      return reply_error(
          "unauthorised: send the read or write token in the message: {\"subscribe\": …, \"token\": …}");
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

  void reply(std::string text) { deliver(std::make_shared<const std::string>(std::move(text))); }

  void handle_omlox(const std::string& text) {
    auto& c = server_->counters;
    OmloxRequest q = parse_omlox_request(text, server_->options.georeferenced);
    if (q.token) access_ = std::max(access_, server_->tokens.access_of(*q.token));
    if (q.error_code == 0 && q.event == OmloxRequest::kSubscribe && access_ == Access::kNone) {
      q.error_code = kOmloxNotAuthorized;
      q.error = "not authorized: give the read or write token (Authorization header or params.token)";
      c.unauthorised.fetch_add(1, std::memory_order_relaxed);
    }
    if (q.error_code != 0) {
      c.ws_rejected.fetch_add(1, std::memory_order_relaxed);
      return reply(omlox_ws_error(q.error_code, q.error));
    }
    std::unique_lock lock(mutex_);
    if (q.event == OmloxRequest::kSubscribe) {
      streams_.insert(q.stream);
      lock.unlock();
      return reply(omlox_ws_subscribed(q.topic, q.subscription_id));
    }
    const bool had = streams_.erase(q.stream) > 0;
    lock.unlock();
    if (!had)
      return reply(omlox_ws_error(kOmloxUnsubscribeFailed, "no such subscription_id on this connection"));
    reply(omlox_ws_unsubscribed(q.subscription_id));
  }

  void write_next() {
    ws_.text(true);
    ws_.async_write(boost::asio::buffer(*queue_.front()),
                    boost::beast::bind_front_handler(&WsSession::on_write, this->shared_from_this()));
  }

  void on_write(boost::beast::error_code ec, size_t) {
    if (ec) {
      queue_.clear();
      return;
    }
    server_->hub.sent.fetch_add(1, std::memory_order_relaxed);
    queue_.pop_front();
    if (!queue_.empty()) write_next();
  }

  boost::beast::websocket::stream<NextLayer> ws_;
  std::shared_ptr<HttpServer::Impl> server_;
  SessionSlot slot_;
  boost::beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  mutable std::mutex mutex_;
  std::set<std::string> tags_;
  std::set<std::string> streams_;  ///< omlox: the stream keys subscribed (omlox_ws.hpp)
  bool all_ = false, subscribed_ = false;
  Access access_;
  bool omlox_;
};

}  // namespace rtls::serve
