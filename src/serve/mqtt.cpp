// MqttClient on libmosquitto's threaded interface: mosquitto_loop_start runs the network thread, which
// also reconnects (reconnect_delay_set); the callbacks below run on it and only touch state under `m`.
#include "rtls/serve/mqtt.hpp"

#include <mosquitto.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <condition_variable>
#include <mutex>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace rtls::serve {
namespace {

// mosquitto_lib_init is not thread-safe and must run once per process; a function-local static is both.
struct Library {
  Library() { mosquitto_lib_init(); }
  ~Library() { mosquitto_lib_cleanup(); }
};
void ensure_library() { static Library library; }

}  // namespace

struct MqttClient::Impl {
  MqttOptions opt;
  MqttHandler handler;
  std::string where;  // "host:port", for error texts
  mosquitto* mosq = nullptr;

  mutable std::mutex m;
  mutable std::condition_variable changed;
  bool connected = false;
  int pending_acks = 0;  // SUBSCRIBEs sent since the last connect and not acknowledged yet
  std::vector<std::string> patterns;
  MqttCounters counters;
  std::unordered_map<int, size_t> outstanding;  // message id → payload bytes, until on_publish
  std::unordered_set<int> acked_early;          // on_publish seen before publish() recorded the id
  size_t outbound = 0;
  std::chrono::steady_clock::time_point progress = std::chrono::steady_clock::now();

  bool stalled_now() const {  // m held
    return outbound > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - progress).count() >=
               opt.stall_after;
  }

  void on_publish(int mid) {
    std::lock_guard lk(m);
    progress = std::chrono::steady_clock::now();
    if (auto it = outstanding.find(mid); it != outstanding.end()) {
      outbound -= std::min(outbound, it->second);
      outstanding.erase(it);
    } else if (connected) {
      acked_early.insert(mid);  // publish() has not recorded it yet
    }
  }

  void error(const std::string& text) {  // m held
    counters.last_error = where + ": " + text;
  }

  // Sends SUBSCRIBE for each filter. The caller raised pending_acks by filters.size() beforehand, because a
  // SUBACK may arrive on the network thread before mosquitto_subscribe returns.
  void send_subscriptions(const std::vector<std::string>& filters) {
    for (const auto& f : filters) {
      const int rc = mosquitto_subscribe(mosq, nullptr, f.c_str(), opt.qos);
      if (rc != MOSQ_ERR_SUCCESS) {
        std::lock_guard lk(m);
        pending_acks = std::max(0, pending_acks - 1);
        ++counters.subscribe_failed;
        error("subscribe '" + f + "': " + mosquitto_strerror(rc));
        changed.notify_all();
      }
    }
  }

  void on_connect(int rc) {
    std::vector<std::string> filters;
    {
      std::lock_guard lk(m);
      if (rc != 0) {
        ++counters.connect_failed;
        error(std::string("connection refused: ") + mosquitto_connack_string(rc));
        return;
      }
      connected = true;
      ++counters.connects;
      filters = patterns;
      pending_acks = static_cast<int>(filters.size());  // with `connected`, so wait_connected() sees both
    }
    changed.notify_all();
    send_subscriptions(filters);  // a clean session starts without subscriptions
  }

  void on_disconnect(int rc) {
    {
      std::lock_guard lk(m);
      if (!connected) return;  // the close that follows a refused CONNACK
      connected = false;
      pending_acks = 0;
      // QoS 0 packets not yet written are dropped with the connection; QoS > 0 ones are resent and
      // acknowledged later (on_publish then finds them gone, which is harmless).
      if (opt.qos == 0) {
        outstanding.clear();
        outbound = 0;
      }
      acked_early.clear();
      ++counters.disconnects;
      if (rc != 0) error(std::string("connection lost: ") + mosquitto_strerror(rc));
    }
    changed.notify_all();
  }

  void on_subscribe(int qos_count, const int* granted) {
    {
      std::lock_guard lk(m);
      pending_acks = std::max(0, pending_acks - 1);
      for (int i = 0; i < qos_count; ++i) {
        if (granted[i] >= 0 && granted[i] <= 2) continue;
        ++counters.subscribe_failed;
        error("the broker refused a subscription");
      }
    }
    changed.notify_all();
  }

  void on_message(const mosquitto_message* msg) {
    const size_t size = msg->payloadlen > 0 ? static_cast<size_t>(msg->payloadlen) : 0;
    {
      std::lock_guard lk(m);
      if (size > opt.max_payload) {
        ++counters.rejected;
        error("message on '" + std::string(msg->topic) + "': payload of " + std::to_string(size) +
              " bytes is above the limit of " + std::to_string(opt.max_payload));
        return;
      }
      ++counters.received;
    }
    try {
      handler(msg->topic, std::string_view(static_cast<const char*>(msg->payload), size));
    } catch (const std::exception& e) {
      std::lock_guard lk(m);
      ++counters.handler_failed;
      error("handler for '" + std::string(msg->topic) + "' threw: " + e.what());
    }
  }
};

MqttClient::MqttClient(const MqttOptions& options, MqttHandler on_message) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.opt = options;
  d.handler = on_message ? std::move(on_message) : [](std::string_view, std::string_view) {};
  d.where = "mqtt://" + options.host + ":" + std::to_string(options.port);
  if (options.host.empty()) throw MqttError("mqtt: no broker host given");
  if (options.port < 1 || options.port > 65535) throw MqttError(d.where + ": port out of range");
  if (options.qos < 0 || options.qos > 2) throw MqttError(d.where + ": qos must be 0, 1 or 2");
  if (options.keepalive < 5 || options.keepalive > 65535)
    throw MqttError(d.where + ": keepalive must be within [5, 65535] s");
  if (options.reconnect_delay < 1 || options.reconnect_delay_max < options.reconnect_delay)
    throw MqttError(d.where + ": reconnect delays must satisfy 1 ≤ reconnect_delay ≤ reconnect_delay_max");
  if (options.client_id.size() > 65535) throw MqttError(d.where + ": client id too long");
  ensure_library();

  // QoS 1 or 2 asks for delivery across reconnects: a persistent session (the broker keeps the
  // subscriptions and queues for the client id), which needs an id of our own.
  const bool clean = options.qos == 0 || options.client_id.empty();
  d.mosq = mosquitto_new(options.client_id.empty() ? nullptr : options.client_id.c_str(), clean, &d);
  if (!d.mosq) throw MqttError(d.where + ": mosquitto_new failed");
  auto check = [&](int rc, const char* what) {
    if (rc == MOSQ_ERR_SUCCESS) return;
    mosquitto_destroy(d.mosq);
    throw MqttError(d.where + ": " + what + ": " + mosquitto_strerror(rc));
  };
  check(mosquitto_int_option(d.mosq, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311), "protocol version");
  if (!options.username.empty())
    check(mosquitto_username_pw_set(d.mosq, options.username.c_str(),
                                    options.password.empty() ? nullptr : options.password.c_str()),
          "credentials");
  check(mosquitto_reconnect_delay_set(d.mosq, static_cast<unsigned>(options.reconnect_delay),
                                      static_cast<unsigned>(options.reconnect_delay_max), true),
        "reconnect delay");
  mosquitto_connect_callback_set(
      d.mosq, [](mosquitto*, void* self, int rc) { static_cast<Impl*>(self)->on_connect(rc); });
  mosquitto_disconnect_callback_set(
      d.mosq, [](mosquitto*, void* self, int rc) { static_cast<Impl*>(self)->on_disconnect(rc); });
  mosquitto_subscribe_callback_set(d.mosq, [](mosquitto*, void* self, int, int count, const int* granted) {
    static_cast<Impl*>(self)->on_subscribe(count, granted);
  });
  mosquitto_message_callback_set(d.mosq, [](mosquitto*, void* self, const mosquitto_message* msg) {
    static_cast<Impl*>(self)->on_message(msg);
  });
  mosquitto_publish_callback_set(
      d.mosq, [](mosquitto*, void* self, int mid) { static_cast<Impl*>(self)->on_publish(mid); });
  check(mosquitto_loop_start(d.mosq), "starting the network thread");
  // A broker that is down now is not an error: the network thread keeps retrying.
  if (const int rc = mosquitto_connect_async(d.mosq, options.host.c_str(), options.port, options.keepalive);
      rc != MOSQ_ERR_SUCCESS) {
    if (rc == MOSQ_ERR_INVAL) {
      mosquitto_loop_stop(d.mosq, true);
      check(rc, "connect");
    }
    std::lock_guard lk(d.m);
    ++d.counters.connect_failed;
    d.error(std::string("connect: ") + mosquitto_strerror(rc));
  }
}

MqttClient::~MqttClient() {
  // A connected client: DISCONNECT ends the network thread's loop. One that is not connected (refused,
  // broker away) can be between a refused CONNACK and its next reconnect, where the disconnecting state
  // is lost and a plain loop_stop waited forever (seen once in Mqtt.Credentials under a starved CPU):
  // its thread is cancelled instead (it sits in select or the back-off sleep, both cancellation points).
  bool connected = false;
  {
    std::lock_guard lk(impl_->m);
    connected = impl_->connected;
  }
  mosquitto_disconnect(impl_->mosq);
  mosquitto_loop_stop(impl_->mosq, !connected);
  mosquitto_destroy(impl_->mosq);
}

bool MqttClient::publish(const std::string& topic, std::string_view payload, bool retain) {
  Impl& d = *impl_;
  {
    std::lock_guard lk(d.m);
    if (d.connected && d.outbound + payload.size() > d.opt.max_outbound) {
      ++d.counters.publish_shed;
      if (d.counters.publish_shed == 1 || d.stalled_now())
        d.error("publish: " + std::to_string(d.outbound) +
                " bytes outstanding (max_outbound): the broker is not reading");
      return false;
    }
    const char* why = !d.connected ? "not connected"
                      : payload.size() > d.opt.max_payload || payload.size() > INT_MAX
                          ? "payload above max_payload"
                          : nullptr;
    if (why) {
      ++d.counters.publish_failed;
      d.error("publish '" + topic + "': " + why);
      return false;
    }
    if (d.outbound == 0) d.progress = std::chrono::steady_clock::now();
    d.outbound += payload.size();  // before the call: on_publish may run before it returns
  }
  int mid = 0;
  const int rc = mosquitto_publish(d.mosq, &mid, topic.c_str(), static_cast<int>(payload.size()),
                                   payload.data(), d.opt.qos, retain);
  std::lock_guard lk(d.m);
  if (rc != MOSQ_ERR_SUCCESS) {
    d.outbound -= std::min(d.outbound, payload.size());
    ++d.counters.publish_failed;
    d.error("publish '" + topic + "': " + mosquitto_strerror(rc));
    return false;
  }
  // on_publish may already have come (and found no entry): then the bytes are not outstanding.
  if (d.acked_early.erase(mid) > 0) {
    d.outbound -= std::min(d.outbound, payload.size());
  } else {
    d.outstanding[mid] = payload.size();
  }
  ++d.counters.published;
  return true;
}

void MqttClient::subscribe(const std::string& pattern) {
  Impl& d = *impl_;
  if (mosquitto_sub_topic_check(pattern.c_str()) != MOSQ_ERR_SUCCESS)
    throw MqttError(d.where + ": '" + pattern + "' is not a valid MQTT topic filter");
  bool now = false;
  {
    std::lock_guard lk(d.m);
    if (std::find(d.patterns.begin(), d.patterns.end(), pattern) != d.patterns.end()) return;
    d.patterns.push_back(pattern);
    now = d.connected;
    if (now) ++d.pending_acks;
  }
  // If a connect races with this, both may send it: a repeated SUBSCRIBE only replaces the subscription.
  if (now) d.send_subscriptions({pattern});
}

bool MqttClient::connected() const {
  std::lock_guard lk(impl_->m);
  return impl_->connected && !impl_->stalled_now();
}

bool MqttClient::wait_connected(double timeout_s) const {
  const Impl& d = *impl_;
  std::unique_lock lk(d.m);
  return d.changed.wait_for(lk, std::chrono::duration<double>(timeout_s),
                            [&] { return d.connected && d.pending_acks == 0; });
}

MqttCounters MqttClient::counters() const {
  std::lock_guard lk(impl_->m);
  MqttCounters c = impl_->counters;
  c.outbound_bytes = impl_->outbound;
  c.stalled = impl_->stalled_now();
  return c;
}

}  // namespace rtls::serve
