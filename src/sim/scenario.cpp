#include "rtls/sim/scenario.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

#include "rtls/core/constants.hpp"
#include "rtls/sim/yaml_field.hpp"

namespace rtls::sim {

namespace {

using Field = YamlField<ScenarioError>;

void check_id(const Field& f, const std::string& id) {
  if (id.empty()) f.fail("empty id");
  if (id.find_first_of(",;#") != std::string::npos)
    f.fail(fmt::format("id '{}' must not contain ',', ';' or '#'", id));
}

ClockModel read_clock(const Field& f) {
  f.allow({"offset", "drift_ppm", "random_walk"});
  return {f.number("offset", 0.0), f.number("drift_ppm", 0.0), f.non_negative("random_walk", 0.0)};
}

void read_materials(const Field& f, std::vector<Material>& out) {
  if (!f.node().IsMap()) f.fail("expected a mapping of material names");
  for (const auto& kv : f.node()) {
    const auto name = kv.first.as<std::string>();
    const Field m = f[name.c_str()];
    m.allow({"excess_per_m", "excess_median", "excess_log_sigma", "excess_jitter", "excess_jitter_rel",
             "attenuation_db", "attenuation_db_per_m", "refraction"});
    auto it = std::find_if(out.begin(), out.end(), [&](const Material& x) { return x.name == name; });
    if (it == out.end()) {
      out.push_back({name});
      it = out.end() - 1;
    }
    Material& x = *it;
    x.excess_per_m = m.non_negative("excess_per_m", x.excess_per_m);
    x.excess_median = m.non_negative("excess_median", x.excess_median);
    x.excess_log_sigma = m.non_negative("excess_log_sigma", x.excess_log_sigma);
    x.excess_jitter = m.non_negative("excess_jitter", x.excess_jitter);
    x.excess_jitter_rel = m.non_negative("excess_jitter_rel", x.excess_jitter_rel);
    x.attenuation_db = m.non_negative("attenuation_db", x.attenuation_db);
    x.attenuation_db_per_m = m.non_negative("attenuation_db_per_m", x.attenuation_db_per_m);
    x.refraction = m.boolean("refraction", x.refraction);
  }
}

int material_index(const Field& f, const std::vector<Material>& materials) {
  const std::string name = f.text();
  for (size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == name) return static_cast<int>(i);
  std::vector<std::string> names;
  for (const auto& m : materials) names.push_back(m.name);
  f.fail(fmt::format("unknown material '{}' (known: {})", name, fmt::join(names, ", ")));
}

Box read_box(const Field& f, const std::vector<Material>& materials) {
  f.allow({"name", "min", "max", "material", "motion"});
  Box b;
  b.name = f.text("name", "");
  b.min = f.vec3("min");
  b.max = f.vec3("max");
  for (int i = 0; i < 3; ++i)
    if (!(b.min(i) < b.max(i))) f["max"].fail("every coordinate must be greater than that of min");
  if (!f.has("material")) f["material"].fail("missing");
  b.material = material_index(f["material"], materials);
  if (f.has("motion")) {
    const Field m = f["motion"];
    m.allow({"amplitude", "period"});
    b.motion_amplitude = m.vec3("amplitude");
    b.motion_period = m.positive("period", 1.0);
  }
  return b;
}

void read_site(const Field& f, Scenario& s) {
  f.allow({"volume", "floors", "floor_slabs", "obstacles"});
  if (f.has("volume")) {
    const Field v = f["volume"];
    v.allow({"min", "max"});
    s.site.min = v.vec3("min");
    s.site.max = v.vec3("max");
    for (int i = 0; i < 3; ++i)
      if (!(s.site.min(i) < s.site.max(i)))
        v["max"].fail("every coordinate must be greater than that of min");
  }
  if (f.has("floors")) {
    const Field fl = f["floors"];
    if (fl.node().IsSequence()) {
      for (size_t i = 0; i < fl.size(); ++i) s.site.floors.push_back(fl.at(i).number());
      if (!std::is_sorted(s.site.floors.begin(), s.site.floors.end())) fl.fail("floor heights must increase");
    } else {
      fl.allow({"count", "spacing", "base"});
      const double count = fl.required_number("count");
      if (count < 1 || count > 1000 || count != std::floor(count))
        fl["count"].fail("must be an integer 1 … 1000");
      const double spacing = fl.positive("spacing", 3.0), base = fl.number("base", 0.0);
      for (int i = 0; i < static_cast<int>(count); ++i) s.site.floors.push_back(base + spacing * i);
    }
  }
  if (f.has("obstacles")) {
    const Field obs = f.sequence("obstacles");
    for (size_t i = 0; i < obs.size(); ++i) s.site.obstacles.push_back(read_box(obs.at(i), s.materials));
  }
  if (f.has("floor_slabs")) {  // one slab per floor, its top at the floor height (a tag stands on it)
    const Field sl = f["floor_slabs"];
    sl.allow({"min", "max", "thickness", "material", "from_floor"});
    if (s.site.floors.empty()) sl.fail("needs site.floors");
    const Vec2 lo = sl.vec2("min"), hi = sl.vec2("max");
    const double th = sl.positive("thickness", 0.01);
    const double from = sl.non_negative("from_floor", 0.0);
    if (!sl.has("material")) sl["material"].fail("missing");
    const int mat = material_index(sl["material"], s.materials);
    for (size_t k = static_cast<size_t>(from); k < s.site.floors.size(); ++k) {
      const double z = s.site.floors[k];
      s.site.obstacles.push_back(
          {fmt::format("slab{}", k), {lo.x(), lo.y(), z - th}, {hi.x(), hi.y(), z}, mat});
    }
  }
}

AnchorSpec read_anchor(const Field& f) {
  f.allow({"id", "position", "survey_error", "antenna_delay", "antenna_delay_error", "clock", "aoa"});
  AnchorSpec a;
  a.id = f.required_text("id");
  check_id(f["id"], a.id);
  a.position = f.vec3("position");
  if (f.has("survey_error")) a.survey_error = f.vec3("survey_error");
  a.antenna_delay = f.number("antenna_delay", 0.0);
  a.antenna_delay_error = f.number("antenna_delay_error", 0.0);
  if (f.has("clock")) a.clock = read_clock(f["clock"]);
  if (f.has("aoa")) {
    const Field q = f["aoa"];
    q.allow({"azimuth_sigma_deg", "elevation_sigma_deg"});
    a.aoa = true;
    a.azimuth_sigma = deg2rad(q.positive("azimuth_sigma_deg", 1.0));
    a.elevation_sigma = deg2rad(q.positive("elevation_sigma_deg", 1.0));
  }
  return a;
}

TagSpec read_tag(const Field& f, const Scenario& s) {
  f.allow({"id", "trajectory", "carrier", "clock", "antenna_offset", "barometer"});
  TagSpec t;
  t.id = f.required_text("id");
  check_id(f["id"], t.id);
  if (!f.has("trajectory")) f["trajectory"].fail("missing");
  const Field tr = f["trajectory"];
  tr.allow({"kind", "points", "speed", "dwell", "loop", "tag_height", "turn_sigma", "bounds"});
  TrajectorySpec& j = t.trajectory;
  j.kind = tr.choice("kind", TrajectoryKind::kStatic,
                     {{"static", TrajectoryKind::kStatic},
                      {"waypoints", TrajectoryKind::kWaypoints},
                      {"stairs", TrajectoryKind::kStairs},
                      {"random_walk", TrajectoryKind::kRandomWalk}});
  const Field pts = tr.sequence("points");
  if (pts.size() == 0) pts.fail("needs at least one point");
  for (size_t i = 0; i < pts.size(); ++i) j.points.push_back(pts.at(i).vec3());
  j.speed = tr.positive("speed", 1.0);
  j.dwell = tr.non_negative("dwell", 0.0);
  j.loop = tr.boolean("loop", false);
  j.tag_height = tr.number("tag_height", 0.0);
  j.turn_sigma = tr.non_negative("turn_sigma", 0.5);
  if (f.has("antenna_offset")) t.antenna_offset = f.vec3("antenna_offset");
  if (f.has("barometer")) {
    const Field b = f["barometer"];
    b.allow({"sigma", "bias"});
    t.barometer.enabled = true;
    t.barometer.sigma = b.positive("sigma", t.barometer.sigma);
    t.barometer.bias = b.number("bias", 0.0);
  }
  if (j.kind == TrajectoryKind::kStairs) {
    if (s.site.floors.empty()) tr["kind"].fail("stairs needs site.floors");
    for (size_t i = 0; i < j.points.size(); ++i) {
      const double fl = j.points[i].z();
      if (fl < 0 || fl != std::floor(fl) || fl >= static_cast<double>(s.site.floors.size()))
        pts.at(i).fail(fmt::format("third value is a floor index, 0 … {}", s.site.floors.size() - 1));
    }
  }
  if (j.kind == TrajectoryKind::kRandomWalk) {
    j.bounds_min = s.site.min;
    j.bounds_max = s.site.max;
    if (tr.has("bounds")) {
      const Field b = tr["bounds"];
      b.allow({"min", "max"});
      j.bounds_min = b.vec3("min");
      j.bounds_max = b.vec3("max");
    }
    if (!(j.bounds_min.x() < j.bounds_max.x() && j.bounds_min.y() < j.bounds_max.y()))
      tr.fail("random_walk needs bounds (or site.volume) with min < max");
  }
  if (f.has("carrier")) {
    const Field c = f["carrier"];
    c.allow({"offset", "radius", "height", "heading_deg"});
    t.carrier.enabled = true;
    t.carrier.offset = c.non_negative("offset", 0.3);
    t.carrier.radius = c.positive("radius", 0.2);
    t.carrier.height = c.positive("height", 1.8);
    t.carrier.heading = deg2rad(c.number("heading_deg", 0.0));
    if (t.carrier.offset <= t.carrier.radius * 0.5 && t.carrier.offset > 0)
      c["offset"].fail("the tag would be inside the body (offset must exceed radius / 2)");
  }
  if (f.has("clock")) t.clock = read_clock(f["clock"]);
  return t;
}

void read_scheme(const Field& f, SchemeSpec& x) {
  f.allow({"kind", "rate", "variant", "reply_time", "reply_time_a", "blink_jitter", "aloha", "frame_duration",
           "packet_loss", "sensitivity_dbm", "inter_anchor_rounds"});
  if (!f.has("kind")) f["kind"].fail("missing");
  x.kind = f.choice("kind", SchemeKind::kTwr,
                    {{"twr", SchemeKind::kTwr}, {"tdoa", SchemeKind::kTdoa}, {"aoa", SchemeKind::kAoa}});
  x.rate = f.positive("rate", x.rate);
  x.variant = f.choice("variant", x.variant,
                       {{"ss", ranging::TwrMethod::kSs},
                        {"sds", ranging::TwrMethod::kSds},
                        {"altds", ranging::TwrMethod::kAltDs},
                        {"ads", ranging::TwrMethod::kAds}});
  x.reply_time = f.positive("reply_time", x.reply_time);
  x.reply_time_a = f.positive("reply_time_a", x.reply_time_a);
  x.blink_jitter = f.probability("blink_jitter", x.blink_jitter);
  x.aloha = f.boolean("aloha", x.aloha);
  x.frame_duration = f.positive("frame_duration", x.frame_duration);
  x.packet_loss = f.probability("packet_loss", x.packet_loss);
  x.sensitivity_dbm = f.number("sensitivity_dbm", x.sensitivity_dbm);
  const double rounds = f.non_negative("inter_anchor_rounds", 0.0);
  if (rounds != std::floor(rounds)) f["inter_anchor_rounds"].fail("must be an integer");
  x.inter_anchor_rounds = static_cast<int>(rounds);
}

void read_noise(const Field& f, NoiseSpec& n) {
  f.allow({"range", "arrival_jitter", "timestamp_resolution", "nlos_angle_factor"});
  if (f.has("range")) {
    const Field r = f["range"];
    r.allow({"sigma", "sigma_per_m", "multipath_probability", "multipath_scale", "close_range", "close_bias",
             "close_sigma", "quantisation"});
    RangeNoise& g = n.range;
    g.sigma = r.non_negative("sigma", g.sigma);
    g.sigma_per_m = r.non_negative("sigma_per_m", g.sigma_per_m);
    g.multipath_probability = r.probability("multipath_probability", g.multipath_probability);
    g.multipath_scale = r.non_negative("multipath_scale", g.multipath_scale);
    g.close_range = r.non_negative("close_range", g.close_range);
    g.close_bias = r.number("close_bias", g.close_bias);
    g.close_sigma = r.non_negative("close_sigma", g.close_sigma);
    g.quantisation = r.non_negative("quantisation", g.quantisation);
  }
  n.arrival_jitter = f.non_negative("arrival_jitter", n.arrival_jitter);
  n.timestamp_resolution = f.non_negative("timestamp_resolution", n.timestamp_resolution);
  n.nlos_angle_factor = f.positive("nlos_angle_factor", n.nlos_angle_factor);
}

}  // namespace

Scenario parse_scenario(std::string_view yaml, std::string_view file) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw ScenarioError(fmt::format("{}:{}: YAML syntax error: {}", file, e.mark.line + 1, e.msg));
  }
  const Field f(root, "", file);
  if (!root.IsMap()) f.fail("expected a mapping with site, anchors, tags, scheme");
  f.allow({"name", "description", "duration", "seed", "site", "materials", "anchors", "sync", "tags",
           "scheme", "noise"});
  Scenario s;
  s.yaml = std::string(yaml);
  s.name = f.text("name", std::string(file));
  s.description = f.text("description", "");
  s.duration = f.positive("duration", s.duration);
  const double seed = f.non_negative("seed", 1.0);
  if (seed != std::floor(seed) || seed > 9.007e15) f["seed"].fail("must be a non-negative integer");
  s.seed = static_cast<uint64_t>(seed);
  s.materials = default_materials();
  if (f.has("materials")) read_materials(f["materials"], s.materials);
  if (f.has("site")) read_site(f["site"], s);

  const Field anchors = f.sequence("anchors");
  std::set<std::string> ids;
  for (size_t i = 0; i < anchors.size(); ++i) {
    s.anchors.push_back(read_anchor(anchors.at(i)));
    if (!ids.insert(s.anchors.back().id).second)
      anchors.at(i)["id"].fail(fmt::format("duplicate anchor id '{}'", s.anchors.back().id));
  }
  if (s.anchors.size() < 2) anchors.fail("needs at least 2 anchors");

  if (f.has("sync")) {
    const Field y = f["sync"];
    y.allow({"kind", "tdc_resolution", "jitter", "interval"});
    s.sync.kind = y.choice("kind", SyncKind::kFibre,
                           {{"wired", SyncKind::kWired},
                            {"fibre", SyncKind::kFibre},
                            {"fiber", SyncKind::kFibre},
                            {"wireless", SyncKind::kWireless},
                            {"none", SyncKind::kNone}});
    s.sync.tdc_resolution = y.non_negative("tdc_resolution", 0.0);
    s.sync.jitter = y.non_negative("jitter", 0.0);
    s.sync.interval = y.positive("interval", 0.1);
  }

  const Field tags = f.sequence("tags");
  if (tags.size() == 0) tags.fail("needs at least one tag");
  std::set<std::string> tag_ids;
  for (size_t i = 0; i < tags.size(); ++i) {
    s.tags.push_back(read_tag(tags.at(i), s));
    if (!tag_ids.insert(s.tags.back().id).second)
      tags.at(i)["id"].fail(fmt::format("duplicate tag id '{}'", s.tags.back().id));
  }
  if (!f.has("scheme")) f["scheme"].fail("missing");
  read_scheme(f["scheme"], s.scheme);
  if (s.scheme.kind == SchemeKind::kAoa &&
      std::none_of(s.anchors.begin(), s.anchors.end(), [](const AnchorSpec& a) { return a.aoa; }))
    f["scheme"]["kind"].fail("aoa needs anchors with an 'aoa' entry");
  if (f.has("noise")) read_noise(f["noise"], s.noise);
  return s;
}

Scenario load_scenario(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(fmt::format("{}: cannot open", path.string()));
  std::stringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), path.filename().string());
}

const std::vector<std::string>& builtin_scenarios() {
  static const std::vector<std::string> names = {
      "fire-rescue",      "fire-rescue-env2", "fire-rescue-env3",  "fire-rescue-env4",  "fire-rescue-env5",
      "fire-rescue-demo", "bielefeld-lab",    "sports-hall-20x20", "sports-hall-20x40", "lecture-hall-aoa"};
  return names;
}

std::filesystem::path resolve_scenario(std::string_view name_or_file,
                                       const std::vector<std::filesystem::path>& dirs) {
  const std::filesystem::path given(name_or_file);
  if (given.has_extension() || given.has_parent_path()) {
    if (std::filesystem::is_regular_file(given)) return given;
    throw ScenarioError(fmt::format("{}: cannot open", given.string()));
  }
  for (const auto& d : dirs) {
    const auto p = d / (std::string(name_or_file) + ".yaml");
    if (std::filesystem::is_regular_file(p)) return p;
  }
  throw ScenarioError(fmt::format("unknown scenario '{}' (built-in: {}; or give a .yaml file)", name_or_file,
                                  fmt::join(builtin_scenarios(), ", ")));
}

}  // namespace rtls::sim
