// The MQTT topic layout (docs/server.md §MQTT) and the tag → shard partition shared by gateways and
// instances.
#include <charconv>
#include <stdexcept>

#include "rtls/serve/mqtt.hpp"

namespace rtls::serve {

std::string topic_level(std::string_view id) {
  if (id.empty()) return "%";
  std::string out;
  out.reserve(id.size());
  for (char c : id) {
    switch (c) {
      case '%':
        out += "%25";
        break;
      case '/':
        out += "%2F";
        break;
      case '+':
        out += "%2B";
        break;
      case '#':
        out += "%23";
        break;
      case '\0':
        out += "%00";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string position_topic(std::string_view site, std::string_view tag) {
  return "rtls/" + topic_level(site) + "/tags/" + topic_level(tag) + "/position";
}

std::string alerts_topic(std::string_view site) { return "rtls/" + topic_level(site) + "/alerts"; }

std::string zone_events_topic(std::string_view site, std::string_view tag) {
  return "rtls/" + topic_level(site) + "/tags/" + topic_level(tag) + "/events";
}

uint32_t fnv1a32(std::string_view text) {
  uint32_t h = 2166136261u;
  for (char c : text) {
    h ^= static_cast<uint8_t>(c);
    h *= 16777619u;
  }
  return h;
}

int ingest_shard(std::string_view tag, int shard_count) {
  if (shard_count < 1) throw std::invalid_argument("ingest_shard: shard_count must be at least 1");
  return static_cast<int>(fnv1a32(tag) % static_cast<uint32_t>(shard_count));
}

std::string ingest_topic(std::string_view site, int shard, bool binary) {
  return "rtls/" + topic_level(site) + "/ingest/" + std::to_string(shard) + (binary ? "/bin" : "");
}

std::vector<std::string> ingest_filters(std::string_view site, int shard) {
  return {ingest_topic(site, shard, false), ingest_topic(site, shard, true)};
}

std::optional<IngestTopic> parse_ingest_topic(std::string_view topic) {
  constexpr std::string_view kRoot = "rtls/", kIngest = "/ingest/";
  if (!topic.starts_with(kRoot)) return std::nullopt;
  topic.remove_prefix(kRoot.size());
  const size_t slash = topic.find('/');
  if (slash == 0 || slash == std::string_view::npos) return std::nullopt;
  IngestTopic out;
  out.site = std::string(topic.substr(0, slash));
  topic.remove_prefix(slash);
  if (!topic.starts_with(kIngest)) return std::nullopt;
  topic.remove_prefix(kIngest.size());
  if (topic.ends_with("/bin")) {
    out.binary = true;
    topic.remove_suffix(4);
  }
  if (topic.empty() || (topic.size() > 1 && topic[0] == '0')) return std::nullopt;
  const auto [end, ec] = std::from_chars(topic.data(), topic.data() + topic.size(), out.shard);
  if (ec != std::errc() || end != topic.data() + topic.size() || out.shard < 0) return std::nullopt;
  return out;
}

}  // namespace rtls::serve
