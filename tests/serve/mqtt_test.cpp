#include "rtls/serve/mqtt.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "support/mosquitto_broker.hpp"

namespace rtls::serve {
namespace {

using namespace std::chrono_literals;

TEST(MqttTopics, Layout) {
  EXPECT_EQ(position_topic("fire-rescue", "FF1"), "rtls/fire-rescue/tags/FF1/position");
  EXPECT_EQ(alerts_topic("fire-rescue"), "rtls/fire-rescue/alerts");
  EXPECT_EQ(ingest_topic("fire-rescue", 3, false), "rtls/fire-rescue/ingest/3");
  EXPECT_EQ(ingest_topic("fire-rescue", 3, true), "rtls/fire-rescue/ingest/3/bin");
  EXPECT_EQ(ingest_filters("s", 12), (std::vector<std::string>{"rtls/s/ingest/12", "rtls/s/ingest/12/bin"}));
  // Ids stay one level and can never be wildcards.
  EXPECT_EQ(topic_level("a/b+c#d%e"), "a%2Fb%2Bc%23d%25e");
  EXPECT_EQ(topic_level(std::string_view("x\0y", 3)), "x%00y");
  EXPECT_EQ(topic_level(""), "%");
  EXPECT_EQ(position_topic("s", "x/+"), "rtls/s/tags/x%2F%2B/position");
}

TEST(MqttTopics, Fnv1aKnownVectors) {
  // Reference values of FNV-1a 32 (Fowler/Noll/Vo test suite).
  EXPECT_EQ(fnv1a32(""), 0x811c9dc5u);
  EXPECT_EQ(fnv1a32("a"), 0xe40c292cu);
  EXPECT_EQ(fnv1a32("foobar"), 0xbf9cf968u);
  EXPECT_EQ(ingest_shard("a", 7), int(0xe40c292cu % 7));  // = 5
  EXPECT_EQ(ingest_shard("a", 7), 5);
  EXPECT_EQ(ingest_shard("foobar", 4), 0);
  EXPECT_EQ(ingest_shard("", 4), 1);
  EXPECT_EQ(ingest_shard("anything", 1), 0);
  EXPECT_THROW(ingest_shard("a", 0), std::invalid_argument);
  std::map<int, int> counts;
  for (int i = 0; i < 1000; ++i) ++counts[ingest_shard("FF" + std::to_string(i), 4)];
  ASSERT_EQ(counts.size(), 4u);
  for (auto [shard, n] : counts) EXPECT_NEAR(n, 250, 50) << "shard " << shard;  // 3.6 σ of a fair split
}

TEST(MqttTopics, ParseIngestTopic) {
  auto t = parse_ingest_topic("rtls/fire-rescue/ingest/3");
  ASSERT_TRUE(t);
  EXPECT_EQ(t->site, "fire-rescue");
  EXPECT_EQ(t->shard, 3);
  EXPECT_FALSE(t->binary);
  t = parse_ingest_topic(ingest_topic("s", 41, true));
  ASSERT_TRUE(t);
  EXPECT_EQ(t->shard, 41);
  EXPECT_TRUE(t->binary);
  for (const char* bad :
       {"rtls/s/ingest/", "rtls/s/ingest/03", "rtls/s/ingest/x", "rtls/s/ingest/-1", "rtls/s/ingest/3/json",
        "rtls//ingest/1", "rtls/s/alerts", "other/s/ingest/1", "rtls/s/ingest/99999999999"})
    EXPECT_FALSE(parse_ingest_topic(bad)) << bad;
}

// Messages received by one client, for waiting on them from the test thread.
struct Inbox {
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::pair<std::string, std::string>> messages;

  MqttHandler handler() {
    return [this](std::string_view topic, std::string_view payload) {
      std::lock_guard lk(m);
      messages.emplace_back(topic, payload);
      cv.notify_all();
    };
  }
  size_t wait_for(size_t n, std::chrono::milliseconds timeout = 5000ms) {
    std::unique_lock lk(m);
    cv.wait_for(lk, timeout, [&] { return messages.size() >= n; });
    return messages.size();
  }
  size_t size() {
    std::lock_guard lk(m);
    return messages.size();
  }
};

MqttOptions at(const test::MosquittoBroker& broker) {
  MqttOptions o;
  o.port = broker.port();
  o.reconnect_delay = 1;
  o.reconnect_delay_max = 1;
  return o;
}

TEST(Mqtt, PublishSubscribeRoundTrip) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("roundtrip");
  Inbox inbox;
  MqttClient sub(at(broker), inbox.handler());
  sub.subscribe("rtls/site/tags/+/position");
  MqttClient pub(at(broker), nullptr);
  ASSERT_TRUE(sub.wait_connected(5));
  ASSERT_TRUE(pub.wait_connected(5));
  const std::string payload = R"({"type": "fix", "id": "FF1", "x": 1.5})";
  EXPECT_TRUE(pub.publish(position_topic("site", "FF1"), payload));
  EXPECT_TRUE(pub.publish(alerts_topic("site"), "{}"));  // not subscribed
  ASSERT_EQ(inbox.wait_for(1), 1u);
  EXPECT_EQ(inbox.messages[0].first, "rtls/site/tags/FF1/position");
  EXPECT_EQ(inbox.messages[0].second, payload);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(inbox.size(), 1u);
  EXPECT_EQ(pub.counters().published, 2u);
  EXPECT_EQ(sub.counters().received, 1u);
  EXPECT_EQ(sub.counters().connects, 1u);
  EXPECT_THROW(sub.subscribe("a/#/b"), MqttError);
  EXPECT_FALSE(pub.publish("a/+/b", "x"));  // wildcards are not topic names
  EXPECT_EQ(pub.counters().publish_failed, 1u);
}

TEST(Mqtt, WildcardFiltersAndExactIngestFilters) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("wildcards");
  Inbox positions, everything, alerts, shard1, overlapping;
  MqttClient a(at(broker), positions.handler()), b(at(broker), everything.handler()),
      c(at(broker), alerts.handler()), d(at(broker), shard1.handler()), e(at(broker), overlapping.handler());
  a.subscribe("rtls/s/tags/+/position");
  b.subscribe("rtls/s/#");
  c.subscribe("rtls/+/alerts");
  for (const auto& f : ingest_filters("s", 1)) d.subscribe(f);
  e.subscribe("rtls/s/ingest/1/#");  // '#' matches the parent level too, and any junk below it
  MqttClient pub(at(broker), nullptr);
  for (auto* cl : {&a, &b, &c, &d, &e, &pub}) ASSERT_TRUE(cl->wait_connected(5));
  for (const char* tag : {"FF1", "FF2", "FF3"}) pub.publish(position_topic("s", tag), tag);
  pub.publish(alerts_topic("s"), "alert");
  pub.publish(alerts_topic("other"), "alert");
  pub.publish(ingest_topic("s", 1, false), "json");
  pub.publish(ingest_topic("s", 1, true), "bin");
  pub.publish(ingest_topic("s", 2, false), "json");
  pub.publish("rtls/s/ingest/1/other", "x");
  EXPECT_EQ(everything.wait_for(8), 8u);
  std::this_thread::sleep_for(150ms);
  EXPECT_EQ(positions.size(), 3u);
  EXPECT_EQ(everything.size(), 8u);
  EXPECT_EQ(alerts.size(), 2u);
  ASSERT_EQ(shard1.size(), 2u);
  EXPECT_EQ(shard1.messages[0].second, "json");
  EXPECT_EQ(shard1.messages[1].second, "bin");
  // Why ingest_filters() is exact: ".../<shard>/#" also takes the bare topic and "rtls/s/ingest/1/other".
  ASSERT_EQ(overlapping.size(), 3u);
  EXPECT_EQ(overlapping.messages[2].first, "rtls/s/ingest/1/other");
}

TEST(Mqtt, Credentials) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("auth", {.users = {{"rtls", "s3cret"}, {"other", "pw"}}});
  auto o = at(broker);
  o.username = "rtls";
  o.password = "wrong";
  MqttClient bad(o, nullptr);
  o.username.clear();
  o.password.clear();
  MqttClient anonymous(o, nullptr);
  o.username = "rtls";
  o.password = "s3cret";
  Inbox inbox;
  MqttClient good(o, inbox.handler());
  good.subscribe("rtls/s/alerts");
  ASSERT_TRUE(good.wait_connected(5));
  EXPECT_TRUE(good.publish(alerts_topic("s"), "hello"));
  EXPECT_EQ(inbox.wait_for(1), 1u);
  EXPECT_FALSE(bad.wait_connected(1.0));
  EXPECT_FALSE(anonymous.connected());
  for (const auto* cl : {&bad, &anonymous}) {
    const auto c = cl->counters();
    EXPECT_GE(c.connect_failed, 1u);
    EXPECT_EQ(c.connects, 0u);
    EXPECT_NE(c.last_error.find("refused"), std::string::npos) << c.last_error;
  }
  EXPECT_FALSE(bad.publish(alerts_topic("s"), "x"));
  EXPECT_EQ(bad.counters().publish_failed, 1u);
  EXPECT_EQ(good.counters().connect_failed, 0u);
}

TEST(Mqtt, ReconnectsAndResubscribesAfterBrokerRestart) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("restart");
  Inbox inbox;
  MqttClient sub(at(broker), inbox.handler());
  sub.subscribe("rtls/s/tags/+/position");
  MqttClient pub(at(broker), nullptr);
  ASSERT_TRUE(sub.wait_connected(5));
  ASSERT_TRUE(pub.wait_connected(5));
  pub.publish(position_topic("s", "FF1"), "before");
  ASSERT_EQ(inbox.wait_for(1), 1u);

  broker.stop();
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while ((sub.connected() || pub.connected()) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  ASSERT_FALSE(sub.connected());
  EXPECT_FALSE(pub.publish(position_topic("s", "FF1"), "while down"));  // fails at once, counted
  EXPECT_EQ(pub.counters().publish_failed, 1u);

  broker.start();  // a fresh broker: no sessions, no subscriptions
  ASSERT_TRUE(sub.wait_connected(10));
  ASSERT_TRUE(pub.wait_connected(10));
  EXPECT_TRUE(pub.publish(position_topic("s", "FF2"), "after"));
  ASSERT_EQ(inbox.wait_for(2), 2u);
  EXPECT_EQ(inbox.messages[1].second, "after");
  const auto c = sub.counters();
  EXPECT_EQ(c.connects, 2u);
  EXPECT_EQ(c.disconnects, 1u);
}

TEST(Mqtt, OversizedPayloadsAreRejectedAndCounted) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("oversized");
  Inbox inbox;
  auto o = at(broker);
  o.max_payload = 1000;
  MqttClient sub(o, inbox.handler());
  sub.subscribe("big/#");
  MqttClient pub(at(broker), nullptr);
  ASSERT_TRUE(sub.wait_connected(5));
  ASSERT_TRUE(pub.wait_connected(5));
  EXPECT_TRUE(pub.publish("big/1", std::string(5000, 'x')));
  EXPECT_TRUE(pub.publish("big/2", std::string(1000, 'y')));  // at the limit: accepted
  ASSERT_EQ(inbox.wait_for(1), 1u);
  EXPECT_EQ(inbox.messages[0].first, "big/2");
  auto c = sub.counters();
  EXPECT_EQ(c.received, 1u);
  EXPECT_EQ(c.rejected, 1u);
  EXPECT_NE(c.last_error.find("5000 bytes"), std::string::npos) << c.last_error;
  // Outgoing payloads above the limit are refused before they reach the broker.
  EXPECT_FALSE(sub.publish("big/3", std::string(1001, 'z')));
  EXPECT_EQ(sub.counters().publish_failed, 1u);
}

TEST(Mqtt, HandlerExceptionsAreCaught) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("handler");
  MqttClient sub(at(broker), [](std::string_view, std::string_view) { throw std::runtime_error("boom"); });
  sub.subscribe("x");
  MqttClient pub(at(broker), nullptr);
  ASSERT_TRUE(sub.wait_connected(5));
  ASSERT_TRUE(pub.wait_connected(5));
  pub.publish("x", "1");
  pub.publish("x", "2");
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (sub.counters().handler_failed < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);
  EXPECT_EQ(sub.counters().handler_failed, 2u);
  EXPECT_NE(sub.counters().last_error.find("boom"), std::string::npos);
  EXPECT_TRUE(sub.connected());
}

TEST(Mqtt, PublishFromManyThreads) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("threads");
  auto o = at(broker);
  o.qos = 1;
  Inbox inbox;
  MqttClient sub(o, inbox.handler());
  sub.subscribe("rtls/s/tags/+/position");
  MqttClient pub(o, nullptr);
  ASSERT_TRUE(sub.wait_connected(5));
  ASSERT_TRUE(pub.wait_connected(5));
  std::vector<std::thread> threads;
  for (int w = 0; w < 4; ++w)
    threads.emplace_back([&pub, w] {
      for (int i = 0; i < 250; ++i)
        pub.publish(position_topic("s", "T" + std::to_string(w)), std::to_string(i));
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(pub.counters().published, 1000u);
  EXPECT_EQ(inbox.wait_for(1000), 1000u);
  std::map<std::string, int> last;  // per publisher thread, messages arrive in order
  for (const auto& [topic, payload] : inbox.messages) {
    const int i = std::stoi(payload);
    auto [it, fresh] = last.emplace(topic, i);
    if (!fresh) {
      EXPECT_EQ(i, it->second + 1) << topic;
      it->second = i;
    }
  }
  EXPECT_EQ(last.size(), 4u);
}

// Two instances owning disjoint shard sets: each tag's ingest reaches exactly one of them.
TEST(Mqtt, ShardsPartitionTagsAcrossInstances) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("shards");
  constexpr int kShards = 4, kTags = 200;
  auto o = at(broker);
  o.qos = 1;
  Inbox first, second;
  MqttClient a(o, first.handler()), b(o, second.handler());
  for (int s : {0, 1})
    for (const auto& f : ingest_filters("site", s)) a.subscribe(f);
  for (int s : {2, 3})
    for (const auto& f : ingest_filters("site", s)) b.subscribe(f);
  MqttClient gateway(o, nullptr);
  for (auto* cl : {&a, &b, &gateway}) ASSERT_TRUE(cl->wait_connected(5));
  for (int i = 0; i < kTags; ++i) {
    const std::string tag = "FF" + std::to_string(i);
    ASSERT_TRUE(gateway.publish(ingest_topic("site", ingest_shard(tag, kShards), i % 2 == 1), tag));
  }
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (first.size() + second.size() < size_t(kTags) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);
  std::this_thread::sleep_for(100ms);  // time for any duplicate to show up
  std::map<std::string, int> seen;
  for (auto* inbox : {&first, &second}) {
    const bool owns_low = inbox == &first;
    for (const auto& [topic, tag] : inbox->messages) {
      ++seen[tag];
      const int shard = ingest_shard(tag, kShards);
      EXPECT_EQ(shard < 2, owns_low) << tag << " on " << topic;
      auto parsed = parse_ingest_topic(topic);
      ASSERT_TRUE(parsed);
      EXPECT_EQ(parsed->shard, shard);
    }
  }
  EXPECT_EQ(seen.size(), size_t(kTags));
  for (const auto& [tag, n] : seen) EXPECT_EQ(n, 1) << tag;
  EXPECT_GT(first.size(), 60u);  // both instances carry load
  EXPECT_GT(second.size(), 60u);
}

TEST(Mqtt, NoBrokerFailsFastAndShutsDown) {
  RTLS_REQUIRE_MOSQUITTO();
  int port = 0;
  {
    test::MosquittoBroker broker("nobroker");  // a port that just had a broker and now has none
    port = broker.port();
  }
  MqttOptions o;
  o.port = port;
  const auto start = std::chrono::steady_clock::now();
  {
    MqttClient client(o, nullptr);
    EXPECT_FALSE(client.wait_connected(0.3));
    EXPECT_FALSE(client.publish("x", "y"));
    EXPECT_EQ(client.counters().publish_failed, 1u);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, 3s);  // the destructor does not wait out a back-off
  o.port = 0;
  EXPECT_THROW(MqttClient(o, nullptr), MqttError);
  o.port = 1883;
  o.qos = 3;
  EXPECT_THROW(MqttClient(o, nullptr), MqttError);
}

// qos: 1 is a promise across reconnects: a persistent session, so what was published while the
// subscriber was away is delivered when it comes back; with qos 0 it is gone.
TEST(Mqtt, QosOneKeepsWhatWasPublishedWhileTheSubscriberWasAway) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("qos1");
  for (const int qos : {1, 0}) {
    MqttOptions o = at(broker);
    o.qos = qos;
    o.client_id = "rtls-qos-test-" + std::to_string(qos);
    Inbox first;
    {
      MqttClient sub(o, first.handler());
      sub.subscribe("rtls/s/ingest/0");
      ASSERT_TRUE(sub.wait_connected(5));
    }  // an orderly disconnect: the session stays with the broker only for qos > 0
    MqttOptions po = at(broker);
    po.qos = 1;
    MqttClient pub(po, nullptr);
    ASSERT_TRUE(pub.wait_connected(5));
    for (int k = 0; k < 5; ++k) EXPECT_TRUE(pub.publish("rtls/s/ingest/0", "m" + std::to_string(k)));
    std::this_thread::sleep_for(200ms);  // the broker has them
    Inbox again;
    MqttClient sub(o, again.handler());
    sub.subscribe("rtls/s/ingest/0");
    ASSERT_TRUE(sub.wait_connected(5));
    if (qos == 1) {
      ASSERT_EQ(again.wait_for(5), 5u) << "qos 1: queued for the persistent session";
      EXPECT_EQ(again.messages.front().second, "m0");
    } else {
      std::this_thread::sleep_for(300ms);
      EXPECT_EQ(again.size(), 0u) << "qos 0: a clean session starts empty";
    }
  }
}

// A broker that hangs (SIGSTOP) keeps its connection open: the client must notice it is not read,
// bound what it holds, and recover when the broker does.
TEST(Mqtt, AStalledBrokerIsDetectedAndTheOutboundQueueIsBounded) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("stall");
  MqttOptions o = at(broker);
  o.max_outbound = 256 << 10;
  o.stall_after = 0.5;
  MqttClient pub(o, nullptr);
  ASSERT_TRUE(pub.wait_connected(5));
  const std::string payload(64 << 10, 'x');
  broker.pause();
  // Publish until the kernel's socket buffers are full and nothing moves any more (bounded: 10 s).
  uint64_t attempts = 0;
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (!pub.counters().stalled && std::chrono::steady_clock::now() < until) {
    ++attempts;
    if (!pub.publish("rtls/s/tags/T/position", payload)) std::this_thread::sleep_for(5ms);
    EXPECT_LE(pub.counters().outbound_bytes, o.max_outbound);
  }
  auto c = pub.counters();
  EXPECT_TRUE(c.stalled) << attempts << " publications, " << c.outbound_bytes << " bytes outstanding";
  EXPECT_FALSE(pub.connected()) << "connected but not reading is not connected";
  EXPECT_GT(c.publish_shed, 0u);
  EXPECT_LE(c.outbound_bytes, o.max_outbound);
  EXPECT_GT(c.outbound_bytes, 0u);
  broker.resume();
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((pub.counters().outbound_bytes > 0 || !pub.connected()) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(20ms);
  c = pub.counters();
  EXPECT_EQ(c.outbound_bytes, 0u);
  EXPECT_FALSE(c.stalled);
  EXPECT_TRUE(pub.publish("rtls/s/tags/T/position", "after"));
}

}  // namespace
}  // namespace rtls::serve
