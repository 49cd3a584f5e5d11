// libFuzzer target: the server's YAML configuration (serve::parse_config). Invariants:
//   - the only exception is serve::ConfigError (a yaml-cpp exception escaping is a finding), and its
//     message names the file first ("fuzz.yaml: ..." or "fuzz.yaml:LINE: ...");
//   - an accepted configuration is consistent: anchors (unless demo) with finite positions and unique
//     ids, a volume with max > min on every axis once there are anchors, increasing floors, at least
//     one pipeline with tag patterns and a one-shot solver, positive limits and intervals, MQTT qos
//     0…2 and shards inside [0, shard_count);
//   - split_host_port on the accepted listen / udp addresses throws nothing but ConfigError and gives
//     a port in range.
// Relative paths resolve against a fixture directory made once per process (a good anchors file, a
// bad one, a token file). Inputs naming /dev, /proc or /sys are skipped: the configuration is trusted
// operator input, and a file that never ends (/dev/zero) or blocks (/dev/stdin) is no parser bug.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "fuzz_check.hpp"
#include "rtls/serve/config.hpp"

namespace {

using namespace rtls;

const std::filesystem::path& fixture() {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("rtls-fuzz-config-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    std::ofstream(d / "anchors.csv") << "id,x,y,z\nA1,0,0,2\nA2,10,0,2\nA3,10,8,2\nA4,0,8,3\n";
    std::ofstream(d / "bad.csv") << "id,x,y\nA1,0,0\n";
    std::ofstream(d / "token") << "s3cret \r\n";
    std::ofstream(d / "empty_token") << "\n";
    std::filesystem::create_directories(d / "dir");
    static std::filesystem::path to_remove;
    to_remove = d;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(to_remove, ec);
    });
    return d;
  }();
  return dir;
}

void check_port(const std::string& text, const char* what, int default_port, int min_port) {
  try {
    const serve::HostPort hp = serve::split_host_port(text, what, default_port, min_port);
    FUZZ_CHECK(!hp.host.empty());
    FUZZ_CHECK(hp.port == default_port || (hp.port >= min_port && hp.port <= 65535));
  } catch (const serve::ConfigError& e) {
    FUZZ_CHECK(*e.what() != '\0');
  }
}

void check(const serve::ServerConfig& c) {
  const serve::Site& s = c.site;
  FUZZ_CHECK(!s.name.empty() && s.name.find_first_of("/#+ ") == std::string::npos);
  FUZZ_CHECK(c.demo || !s.anchors.empty());
  std::set<std::string> ids;
  for (const auto& a : s.anchors.all()) {
    FUZZ_CHECK(!a.id.empty() && ids.insert(a.id).second);
    FUZZ_CHECK(a.position.allFinite() && std::isfinite(a.antenna_delay));
  }
  FUZZ_CHECK(s.min.allFinite() && s.max.allFinite());
  if (!s.anchors.empty()) FUZZ_CHECK((s.max.array() > s.min.array()).all());
  FUZZ_CHECK(std::isfinite(s.floor_tolerance) && s.floor_tolerance >= 0.0);
  for (size_t i = 0; i < s.floors.size(); ++i) {
    FUZZ_CHECK(std::isfinite(s.floors[i].z));
    if (i > 0) FUZZ_CHECK(s.floors[i].z > s.floors[i - 1].z);
  }
  std::set<std::string> zone_names;
  for (const auto& z : s.zones) {
    FUZZ_CHECK(zone_names.insert(z.name).second && z.polygon.size() >= 3);
    for (const auto& v : z.polygon) FUZZ_CHECK(v.allFinite());
    FUZZ_CHECK(serve::polygon_area2(z.polygon) != 0.0 && !serve::polygon_self_intersects(z.polygon));
    FUZZ_CHECK(z.bottom() < z.top() && std::isfinite(z.dwell) && z.dwell >= 0);
    FUZZ_CHECK(z.floor < static_cast<int>(s.floors.size()));
  }

  FUZZ_CHECK(!c.pipelines.empty());
  for (const auto& p : c.pipelines) {
    FUZZ_CHECK(!p.tags.empty());
    FUZZ_CHECK(p.solver != Method::kKf && p.solver != Method::kEkf && p.solver != Method::kUkf);
    FUZZ_CHECK(p.tracker.accel_density > 0 && p.tracker.jerk_density > 0 && p.tracker.max_gap > 0);
    FUZZ_CHECK(std::isfinite(p.tracker.gate.threshold) && p.tracker.gate.threshold > 0);
    FUZZ_CHECK(p.solve.noise.range_sigma > 0 && p.solve.noise.tdoa_sigma > 0 && p.solve.noise.aoa_sigma > 0);
    FUZZ_CHECK(std::isfinite(p.max_residual) && p.max_residual >= 0);
  }
  FUZZ_CHECK(c.max_request_bytes > 0 && c.max_subscriptions > 0 && c.max_connections > 0);
  FUZZ_CHECK(c.live.max_tags > 0 && c.live.queue_capacity > 0 && c.live.workers >= 0);
  FUZZ_CHECK(c.live.tag_timeout > 0 && c.live.assembler.max_wait > 0 && c.live.assembler.window >= 0);
  FUZZ_CHECK(c.udp_receive_buffer >= 0);
  FUZZ_CHECK(c.alerts.no_motion_after > 0 && c.alerts.no_motion_radius > 0 && c.alerts.lost_after > 0);
  if (c.mqtt) {
    FUZZ_CHECK(c.mqtt_options.qos >= 0 && c.mqtt_options.qos <= 2);
    FUZZ_CHECK(c.mqtt_options.port > 0 && c.mqtt_options.port <= 65535 && c.shard_count > 0);
    for (int shard : c.shards) FUZZ_CHECK(shard >= 0 && shard < c.shard_count);
  }
  if (c.history) {
    FUZZ_CHECK(!c.history_options.path.empty());
    FUZZ_CHECK(c.history_options.batch_rows > 0 && c.history_options.flush_interval > 0);
    FUZZ_CHECK(c.history_interval >= 0 && std::isfinite(c.history_options.retention));
  }
  if (c.demo) FUZZ_CHECK(c.demo_options.speed > 0 && c.demo_options.duration > 0);

  check_port(c.listen, "server.listen", -1, 0);
  if (!c.udp.empty()) check_port(c.udp, "ingest.udp", -1, 1);
  if (c.mqtt) check_port(c.mqtt_options.host, "mqtt.host", 1883, 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view yaml(reinterpret_cast<const char*>(data), size);
  for (const std::string_view device : {"/dev", "/proc", "/sys"})
    if (yaml.find(device) != std::string_view::npos) return 0;
  try {
    check(serve::parse_config(yaml, "fuzz.yaml", fixture()));
  } catch (const serve::ConfigError& e) {
    const std::string_view what = e.what();
    FUZZ_CHECK(what.starts_with("fuzz.yaml:"));
  }
  return 0;
}
