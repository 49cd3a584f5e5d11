#include "rtls/serve/config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "rtls/core/method_names.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/serve/address_filter.hpp"
#include "rtls/sim/yaml_field.hpp"
#include "zone_config.hpp"

namespace rtls::serve {
namespace {

using Field = sim::YamlField<ConfigError>;

// A count or size: a whole number within [lo, hi] (a float cast of 1e300 would be undefined).
template <typename T>
T whole(const Field& f, const char* key, T fallback, double lo, double hi) {
  if (!f.has(key)) return fallback;
  const double v = f[key].number();
  if (!(v >= lo && v <= hi) || v != std::floor(v))
    f[key].fail(fmt::format("must be a whole number in [{}, {}]", lo, hi));
  return static_cast<T>(v);
}

void read_site(const Field& f, Site& site) {
  f.allow({"name", "volume", "floors", "zones", "zone_exit", "floor_tolerance"});
  site.name = f.text("name", site.name);
  if (site.name.empty() || site.name.find_first_of("/#+ ") != std::string::npos)
    f["name"].fail("must be non-empty, without '/', '#', '+' or spaces (it is an MQTT topic level)");
  if (f.has("volume")) {
    const Field v = f["volume"];
    v.allow({"min", "max"});
    site.min = v.vec3("min");
    site.max = v.vec3("max");
    if ((site.max.array() <= site.min.array()).any()) v.fail("max must exceed min on every axis");
  }
  site.floor_tolerance = f.non_negative("floor_tolerance", site.floor_tolerance);
  if (f.has("floors")) {
    const Field fl = f["floors"];
    if (fl.node().IsSequence()) {
      for (size_t i = 0; i < fl.size(); ++i) {
        const Field e = fl.at(i);
        Floor floor;
        if (e.node().IsMap()) {
          e.allow({"name", "z"});
          floor.z = e.required_number("z");
          floor.name = e.text("name", fmt::format("{}", i));
        } else {
          floor.z = e.number();
          floor.name = fmt::format("{}", i);
        }
        if (!site.floors.empty() && floor.z <= site.floors.back().z) e.fail("floor heights must increase");
        site.floors.push_back(floor);
      }
    } else {
      fl.allow({"count", "spacing", "base"});
      const double count = whole<int>(fl, "count", 1, 1, 1000);
      const double spacing = fl.positive("spacing", 3.0);
      const double base = fl.number("base", 0.0);
      for (int i = 0; i < static_cast<int>(count); ++i) {
        const double z = base + spacing * i;
        // A spacing too small to tell floors apart, or so large that heights overflow, is no building.
        if (!std::isfinite(z) || (i > 0 && !(z > site.floors.back().z)))
          fl.fail("count, spacing and base must give finite, increasing floor heights");
        site.floors.push_back({fmt::format("{}", i), z});
      }
    }
  }
  if (f.has("zones")) read_zones(f.sequence("zones"), site);
  if (f.has("zone_exit")) read_zone_exit(f["zone_exit"], site.zone_exit);
}

void read_anchors(const Field& root, Site& site, const std::filesystem::path& base_dir) {
  if (root.has("anchors_file")) {
    std::filesystem::path p = root.required_text("anchors_file");
    if (p.is_relative()) p = base_dir / p;
    io::Diagnostics diag(io::Policy::kStrict);
    try {
      site.anchors = io::read_anchors(p, diag);
    } catch (const std::exception& e) {
      root["anchors_file"].fail(e.what());
    }
    for (const auto& a : site.anchors.all())
      if (!(a.position.cwiseAbs().maxCoeff() <= 1e7))
        root["anchors_file"].fail(fmt::format("anchor '{}': coordinates beyond 10 000 km", a.id));
  }
  if (root.has("anchors")) {
    const Field as = root.sequence("anchors");
    for (size_t i = 0; i < as.size(); ++i) {
      const Field a = as.at(i);
      a.allow({"id", "position", "antenna_delay"});
      Anchor anchor{a.required_text("id"), a.vec3("position"), a.number("antenna_delay", 0.0)};
      if (anchor.id.empty()) a["id"].fail("empty id");
      // Site coordinates are metres of one building or campus: beyond 10 000 km the 1 m margin of
      // the default volume would round away.
      if (!(anchor.position.cwiseAbs().maxCoeff() <= 1e7)) a["position"].fail("coordinates beyond 10 000 km");
      if (!site.anchors.add(anchor)) a["id"].fail(fmt::format("duplicate anchor id '{}'", anchor.id));
    }
  }
}

}  // namespace

void fit_volume_to_anchors(Site& site) {
  if (site.anchors.empty() || site.max != site.min) return;
  {  // no volume: the anchors' box, grown by 1 m
    site.min = site.max = site.anchors.position(0);
    for (const auto& a : site.anchors.all()) {
      site.min = site.min.cwiseMin(a.position);
      site.max = site.max.cwiseMax(a.position);
    }
    site.min.array() -= 1.0;
    site.max.array() += 1.0;
  }
}

namespace {

// nlos: {model: FILE, mitigation: weight, bias_model: FILE, sigma_factor: 10, min_measurements: 4}. Only
// the paths are read here: the models are loaded with the server (load_pipeline_models), so that
// parsing a configuration needs none of the machine-learning libraries.
void read_pipeline_nlos(const Field& f, const std::filesystem::path& base_dir, engine::PipelineNlos& n) {
  f.allow({"model", "mitigation", "bias_model", "sigma_factor", "min_measurements"});
  const auto path = [&](const char* key) {
    const std::filesystem::path p = f.required_text(key);
    if (p.empty()) f[key].fail("empty path");
    return (p.is_relative() ? base_dir / p : p).string();
  };
  n.model_path = path("model");
  n.mitigation.mode = f.choice("mitigation", nlos::Mitigation::kWeight,
                               {{"weight", nlos::Mitigation::kWeight},
                                {"scale", nlos::Mitigation::kScale},
                                {"exclude", nlos::Mitigation::kExclude},
                                {"correct", nlos::Mitigation::kCorrect},
                                {"none", nlos::Mitigation::kNone}});
  if (f.has("bias_model")) n.bias_path = path("bias_model");
  if (n.mitigation.mode == nlos::Mitigation::kCorrect && n.bias_path.empty())
    f["mitigation"].fail("correct needs bias_model (a range-error model: rtls nlos train --target error)");
  n.mitigation.sigma_factor = f.positive("sigma_factor", n.mitigation.sigma_factor);
  if (n.mitigation.sigma_factor < 1.0) f["sigma_factor"].fail("must be at least 1");
  n.mitigation.min_measurements = whole<int>(f, "min_measurements", n.mitigation.min_measurements, 1, 48);
}

engine::PipelineSpec read_pipeline(const Field& f, size_t index, const std::filesystem::path& base_dir) {
  f.allow({"name",    "tags",   "solver",     "filter",      "motion",      "accel_density", "jerk_density",
           "dims",    "height", "tdoa_noise", "range_sigma", "tdoa_sigma",  "aoa_sigma_deg", "max_residual",
           "max_gap", "gate",   "nlos",       "smooth_lag",  "learn_noise", "confirm_epochs"});
  engine::PipelineSpec p = default_pipeline();
  p.name = f.text("name", fmt::format("pipeline{}", index));
  if (f.has("tags")) {
    p.tags.clear();
    const Field t = f["tags"];
    if (t.node().IsSequence()) {
      for (size_t i = 0; i < t.size(); ++i) p.tags.push_back(t.at(i).text());
    } else {
      p.tags.push_back(t.text());
    }
    if (p.tags.empty()) t.fail("needs at least one tag pattern");
  }
  if (f.has("solver")) {
    const std::string s = f["solver"].text();
    const auto m = method_from_name(s);
    if (!m || *m == Method::kKf || *m == Method::kEkf || *m == Method::kUkf)
      f["solver"].fail(fmt::format("unknown one-shot solver '{}' (one of: {})", s, method_list(true)));
    p.solver = *m;
  }
  enum class F { kNone, kKf, kEkf, kUkf };
  const F filter = f.choice("filter", p.filter ? F::kEkf : F::kNone,
                            {{"none", F::kNone}, {"kf", F::kKf}, {"ekf", F::kEkf}, {"ukf", F::kUkf}});
  p.filter.reset();
  if (filter == F::kKf) p.filter = track::FilterKind::kKf;
  if (filter == F::kEkf) p.filter = track::FilterKind::kEkf;
  if (filter == F::kUkf) p.filter = track::FilterKind::kUkf;
  p.tracker.motion = f.choice(
      "motion", p.tracker.motion,
      {{"cv", track::MotionKind::kConstantVelocity}, {"ca", track::MotionKind::kConstantAcceleration}});
  p.tracker.accel_density = f.positive("accel_density", p.tracker.accel_density);
  p.tracker.jerk_density = f.positive("jerk_density", p.tracker.jerk_density);
  p.tracker.max_gap = f.positive("max_gap", p.tracker.max_gap);
  p.tracker.smooth_lag = f.non_negative("smooth_lag", p.tracker.smooth_lag);
  p.tracker.adaptive.enabled = f.boolean("learn_noise", p.tracker.adaptive.enabled);
  if (f.has("confirm_epochs")) {
    const double n = f["confirm_epochs"].number();
    if (!(n >= 0 && n <= 1000 && n == std::floor(n)))
      f["confirm_epochs"].fail("must be a whole number 0…1000");
    p.tracker.confirm.enabled = n > 0;
    if (n > 0) p.tracker.confirm.epochs = static_cast<int>(n);
  }
  if (p.tracker.smooth_lag > 0 && !p.filter) f["smooth_lag"].fail("needs a filter (kf, ekf or ukf)");
  if (f.has("gate")) {
    const Field g = f["gate"];
    g.allow({"enabled", "threshold"});
    p.tracker.gate.enabled = g.boolean("enabled", p.tracker.gate.enabled);
    p.tracker.gate.threshold = g.positive("threshold", p.tracker.gate.threshold);
  }
  const double dims = f.number("dims", 3);
  if (dims != 2 && dims != 3) f["dims"].fail("must be 2 or 3");
  if (dims == 2) {
    if (!f.has("height")) f["height"].fail("dims: 2 needs the fixed tag height");
    p.solve.fixed_height = f["height"].number();
  }
  p.solve.noise.tdoa_noise =
      f.choice("tdoa_noise", p.solve.noise.tdoa_noise,
               {{"correlated", TdoaNoise::kCorrelated}, {"independent", TdoaNoise::kIndependent}});
  p.solve.noise.range_sigma = f.positive("range_sigma", p.solve.noise.range_sigma);
  p.solve.noise.tdoa_sigma = f.positive("tdoa_sigma", p.solve.noise.tdoa_sigma);
  p.solve.noise.aoa_sigma = deg2rad(f.positive("aoa_sigma_deg", rad2deg(p.solve.noise.aoa_sigma)));
  p.max_residual = f.non_negative("max_residual", 0.0);
  if (f.has("nlos")) read_pipeline_nlos(f["nlos"], base_dir, p.nlos);
  return p;
}

}  // namespace

engine::PipelineSpec default_pipeline() {
  engine::PipelineSpec p;
  p.name = "default";
  p.solver = Method::kConsensus;  // the EKF's (re)start; the one-shot fix when filter: none
  p.filter = track::FilterKind::kEkf;
  return p;
}

ServerConfig demo_config() {
  ServerConfig c;
  c.demo = true;
  engine::PipelineSpec p = default_pipeline();
  p.name = "firefighters";
  p.solver = Method::kGn;
  p.filter = track::FilterKind::kKf;
  p.tracker.accel_density = 1.0;
  // The glass slabs bias the TDOAs by decimetres: with 0.25 m the 95 % radius (~0.24 m) matches the
  // error (2D RMSE ~0.21 m; docs/server.md §Demo).
  p.solve.noise.tdoa_sigma = 0.25;
  c.pipelines = {p};
  c.demo_outages = {{"FF6", 60.0, 90.0}};
  c.site.zones = {
      Zone::box("building", {15.0, 15.0, 0.0}, {45.0, 45.0, 30.0})};  // scenarios/fire-rescue-demo.yaml
  return c;
}

namespace {

void read_server(const Field& s, const std::filesystem::path& base_dir, ServerConfig& c) {
  s.allow({"listen", "token", "token_file", "read_token", "read_token_file", "tls", "max_request_bytes",
           "max_subscriptions", "max_connections", "web_root", "instance", "log_level"});
  if (s.has("log_level")) {
    try {
      c.log_level = log_level_from_name(s["log_level"].text());
    } catch (const std::invalid_argument& e) {
      s["log_level"].fail(e.what());
    }
  }
  c.max_connections = whole<size_t>(s, "max_connections", c.max_connections, 1, 1e6);
  c.listen = s.text("listen", c.listen);
  const auto token = [&](const char* key, const char* file_key) {
    std::string t = s.text(key, "");
    if (!s.has(file_key)) return t;
    if (!t.empty()) s[file_key].fail(fmt::format("give {} or {}, not both", key, file_key));
    std::filesystem::path p = s.required_text(file_key);
    if (p.is_relative()) p = base_dir / p;
    try {
      return read_token_file(p);
    } catch (const ConfigError& e) {
      s[file_key].fail(e.what());
    }
    return t;
  };
  c.token = token("token", "token_file");
  c.read_token = token("read_token", "read_token_file");
  if (!c.read_token.empty() && c.token.empty())
    s["read_token"].fail(
        "a read token needs a write token (server.token or token_file): otherwise writes are open");
  if (!c.read_token.empty() && c.read_token == c.token)
    s["read_token"].fail("the read token equals the write token");
  if (s.has("tls")) {
    const Field t = s["tls"];
    t.allow({"cert", "key"});
    c.tls.cert = t.required_text("cert");
    c.tls.key = t.required_text("key");
    if (c.tls.cert.is_relative()) c.tls.cert = base_dir / c.tls.cert;
    if (c.tls.key.is_relative()) c.tls.key = base_dir / c.tls.key;
  }
  c.max_subscriptions = whole<size_t>(s, "max_subscriptions", c.max_subscriptions, 1, 1e6);
  c.max_request_bytes = whole<size_t>(s, "max_request_bytes", c.max_request_bytes, 1, 1 << 30);
  if (s.has("web_root")) c.web_root = s["web_root"].text();
  c.instance = s.text("instance", c.instance);
}

void read_ingest(const Field& i, ServerConfig& c) {
  i.allow({"udp", "udp_receive_buffer", "udp_allow", "window", "max_wait", "workers", "queue", "max_tags",
           "tag_timeout", "max_time_jump"});
  c.udp = i.text("udp", "");
  c.udp_receive_buffer = whole<int>(i, "udp_receive_buffer", c.udp_receive_buffer, 0, 1 << 30);
  if (i.has("udp_allow")) {
    const Field a = i.sequence("udp_allow");
    for (size_t k = 0; k < a.size(); ++k) c.udp_allow.push_back(a.at(k).text());
    try {
      AddressFilter check(c.udp_allow);
    } catch (const std::invalid_argument& e) {
      a.fail(e.what());
    }
  }
  c.live.max_tags = whole<size_t>(i, "max_tags", c.live.max_tags, 1, 1e7);
  c.live.tag_timeout = i.positive("tag_timeout", c.live.tag_timeout);
  c.live.time.max_jump = i.positive("max_time_jump", c.live.time.max_jump);
  c.live.assembler.window = i.non_negative("window", c.live.assembler.window);
  c.live.assembler.max_wait = i.positive("max_wait", c.live.assembler.max_wait);
  c.live.workers = whole<int>(i, "workers", 0, 0, 256);
  c.live.queue_capacity = whole<size_t>(i, "queue", c.live.queue_capacity, 1, 1 << 24);
}

void read_mqtt(const Field& m, ServerConfig& c) {
  m.allow({"host", "port", "username", "password", "client_id", "publish", "subscribe", "shard_count",
           "shards", "qos", "max_outbound"});
  c.mqtt = true;
  c.mqtt_options.host = m.text("host", c.mqtt_options.host);
  c.mqtt_options.port = whole<int>(m, "port", c.mqtt_options.port, 1, 65535);
  const double qos = m.number("qos", 0);
  if (qos != 0 && qos != 1 && qos != 2) m["qos"].fail("must be 0, 1 or 2");
  c.mqtt_options.qos = static_cast<int>(qos);
  c.mqtt_options.max_outbound = whole<size_t>(m, "max_outbound", c.mqtt_options.max_outbound, 1, 1 << 30);
  c.mqtt_options.username = m.text("username", "");
  c.mqtt_options.password = m.text("password", "");
  c.mqtt_options.client_id = m.text("client_id", "");
  c.mqtt_publish = m.boolean("publish", true);
  c.mqtt_subscribe = m.boolean("subscribe", true);
  c.shard_count = whole<int>(m, "shard_count", 1, 1, 4096);
  if (m.has("shards")) {
    c.shards.clear();
    const Field s = m.sequence("shards");
    for (size_t k = 0; k < s.size(); ++k) {
      const double v = s.at(k).number();
      if (!(v >= 0 && v < c.shard_count) || v != std::floor(v))
        s.at(k).fail(fmt::format("shard must be an integer in [0, {})", c.shard_count));
      c.shards.push_back(static_cast<int>(v));
    }
  } else {
    c.shards.clear();
    for (int k = 0; k < c.shard_count; ++k) c.shards.push_back(k);
  }
}

void read_history(const Field& h, const std::filesystem::path& base_dir, ServerConfig& c) {
  h.allow({"path", "retention", "batch_rows", "flush_interval", "interval", "max_lag", "max_queue"});
  c.history_options.max_lag = h.positive("max_lag", c.history_options.max_lag);
  c.history_options.max_queue = whole<size_t>(h, "max_queue", c.history_options.max_queue, 1, 1 << 26);
  c.history_interval = h.non_negative("interval", 0.0);
  std::filesystem::path p = h.required_text("path");
  // "none" means off, as --history none does: never a database file named "none".
  c.history = p != "none";
  if (!c.history) return;
  if (p.empty()) h["path"].fail("empty path (use none to turn the history off)");
  if (p.is_relative()) p = base_dir / p;
  c.history_options.path = p;
  c.history_options.retention = h.number("retention", c.history_options.retention);
  c.history_options.batch_rows = whole<int>(h, "batch_rows", c.history_options.batch_rows, 1, 1 << 20);
  c.history_options.flush_interval = h.positive("flush_interval", c.history_options.flush_interval);
}

void read_alerts(const Field& a, ServerConfig& c) {
  a.allow({"no_motion_after", "no_motion_radius", "lost_after"});
  c.alerts.no_motion_after = a.positive("no_motion_after", c.alerts.no_motion_after);
  c.alerts.no_motion_radius = a.positive("no_motion_radius", c.alerts.no_motion_radius);
  c.alerts.lost_after = a.positive("lost_after", c.alerts.lost_after);
}

// Checked here as far as it can be without PROJ (the config fuzzer does not link it); the server
// builds the transform when it starts, and an unknown CRS stops it there.
void read_georeference(const Field& g, ServerConfig& c) {
  g.allow({"lat", "lon", "height", "crs", "origin", "x_bearing"});
  GeoreferenceSpec& r = c.georeference;
  const bool projected = g.has("crs");
  if (projected && (g.has("lat") || g.has("lon") || g.has("height")))
    g["crs"].fail("give lat/lon/height (topocentric) or crs/origin (projected), not both");
  if (projected) {
    r.kind = GeoreferenceSpec::Kind::kProjected;
    r.crs = g.required_text("crs");
    if (r.crs.empty()) g["crs"].fail("empty CRS (e.g. EPSG:25832)");
    r.origin = g.vec3("origin");
  } else {
    if (g.has("origin"))
      g["origin"].fail("origin goes with crs; a topocentric georeference takes lat, lon, height");
    r.kind = GeoreferenceSpec::Kind::kTopocentric;
    r.lat = g.required_number("lat");
    r.lon = g.required_number("lon");
    if (std::abs(r.lat) > 90.0) g["lat"].fail("must lie in [-90, 90] degrees");
    if (std::abs(r.lon) > 180.0) g["lon"].fail("must lie in [-180, 180] degrees");
    r.height = g.number("height", 0.0);
  }
  r.x_bearing = g.number("x_bearing", r.x_bearing);
  if (std::abs(r.x_bearing) > 360.0) g["x_bearing"].fail("must lie in [-360, 360] degrees");
}

void read_demo(const Field& d, ServerConfig& c) {
  d.allow({"scenario", "speed", "duration", "seed"});
  c.demo = true;
  c.demo_options.scenario = d.text("scenario", c.demo_options.scenario);
  c.demo_options.speed = d.positive("speed", c.demo_options.speed);
  c.demo_options.duration = d.positive("duration", c.demo_options.duration);
  c.demo_options.seed = whole<uint64_t>(d, "seed", 1, 0, 9007199254740992.0);
}

}  // namespace

ServerConfig parse_config(std::string_view yaml, std::string_view file,
                          const std::filesystem::path& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}:{}: {}", file, e.mark.line + 1, e.msg));
  }
  const Field f(root, "", file);
  if (!root.IsMap()) f.fail("expected a mapping");
  f.allow({"site", "anchors", "anchors_file", "server", "ingest", "mqtt", "history", "alerts", "pipelines",
           "demo", "georeference"});
  ServerConfig c;
  if (f.has("site")) read_site(f["site"], c.site);
  read_anchors(f, c.site, base_dir);
  if (f.has("server")) read_server(f["server"], base_dir, c);
  if (f.has("georeference")) read_georeference(f["georeference"], c);
  if (f.has("ingest")) read_ingest(f["ingest"], c);
  if (f.has("mqtt")) read_mqtt(f["mqtt"], c);
  if (f.has("history")) read_history(f["history"], base_dir, c);
  if (f.has("alerts")) read_alerts(f["alerts"], c);
  if (f.has("pipelines")) {
    const Field ps = f.sequence("pipelines");
    for (size_t k = 0; k < ps.size(); ++k) c.pipelines.push_back(read_pipeline(ps.at(k), k, base_dir));
  }
  if (c.pipelines.empty()) c.pipelines.push_back(default_pipeline());
  if (c.site.anchors.empty() && !f.has("demo")) f.fail("no anchors: give 'anchors' or 'anchors_file'");
  fit_volume_to_anchors(c.site);
  if (f.has("demo")) read_demo(f["demo"], c);
  return c;
}

std::string read_token_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw ConfigError(fmt::format("{}: not a regular file", path.string()));
  if (std::filesystem::file_size(path, ec) > 4096)
    throw ConfigError(fmt::format("{}: a token file holds one line", path.string()));
  std::ifstream in(path);
  std::string token;
  if (!in || !std::getline(in, token))
    throw ConfigError(fmt::format("{}: cannot read the token", path.string()));
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ' || token.back() == '\t'))
    token.pop_back();
  if (token.empty()) throw ConfigError(fmt::format("{}: the token is empty", path.string()));
  return token;
}

ServerConfig load_config(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(fmt::format("{}: cannot read the file", path.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str(), path.string(), path.parent_path());
}

HostPort split_host_port(const std::string& text, const char* what, int default_port, int min_port) {
  const size_t colon = text.rfind(':');
  HostPort hp{text.substr(0, colon), default_port};
  // An IPv6 literal comes in brackets so that its colons are not the port's: [::1]:9000.
  if (hp.host.size() >= 2 && hp.host.front() == '[' && hp.host.back() == ']')
    hp.host = hp.host.substr(1, hp.host.size() - 2);
  if (hp.host.empty()) throw ConfigError(fmt::format("{} '{}': no host", what, text));
  if (colon == std::string::npos) {
    if (default_port < 0) throw ConfigError(fmt::format("{} '{}': expected host:port", what, text));
    return hp;
  }
  const std::string port = text.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(port) < min_port || std::stoi(port) > 65535)
    throw ConfigError(
        fmt::format("{} '{}': bad port, expected host:port with a port {} … 65535", what, text, min_port));
  hp.port = std::stoi(port);
  return hp;
}

}  // namespace rtls::serve
