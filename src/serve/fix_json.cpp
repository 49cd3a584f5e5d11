#include "rtls/serve/fix_json.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <iterator>

namespace rtls::serve {
namespace {

void append_number(std::string& out, double v) {
  if (std::isfinite(v)) {
    fmt::format_to(std::back_inserter(out), "{:.6g}", v);
  } else {
    out += "null";
  }
}

void append_coord(std::string& out, double v) { append_json_fixed(out, v, 4); }  // 0.1 mm

// "channel": what NLOS identification made of the fix's measurements (only when a model ran).
void append_channel(std::string& out, const FixChannel& c) {
  fmt::format_to(std::back_inserter(out),
                 ",\"channel\":{{\"judged\":{},\"nlos\":{},\"mp\":{},\"down_weighted\":{},\"excluded\":{},"
                 "\"corrected\":{},\"without_diagnostics\":{},\"links\":[",
                 c.judged, c.nlos, c.mp, c.down_weighted, c.excluded, c.corrected, c.without_diagnostics);
  for (size_t i = 0; i < c.links.size(); ++i) {
    if (i) out += ',';
    out += "{\"anchor\":";
    append_json_string(out, c.links[i].anchor);
    out += ",\"class\":";
    append_json_string(out, link_channel_name(c.links[i].channel));
    out += ",\"p_los\":";
    append_number(out, c.links[i].p_los);
    out += '}';
  }
  out += "]}";
}

}  // namespace

double radius95(const Mat3& cov) {
  const Eigen::Matrix2d c = cov.topLeftCorner<2, 2>();
  if (!c.allFinite()) return kNaN;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c, Eigen::EigenvaluesOnly);
  return 2.4477 * std::sqrt(std::max(0.0, es.eigenvalues()(1)));
}

double fix_quality(const Fix& fix) {
  const double r = radius95(fix.cov);
  if (!std::isfinite(r)) return 0.0;
  double q = 1.0 / (1.0 + (r / 0.3) * (r / 0.3));
  using namespace fix_flag;
  if (fix.flags & (kWeakGeometry | kHighResidual | kCoasted | kDiverged | kGateOpen)) q *= 0.5;
  return q;
}

void append_fix_json(std::string& out, const Fix& fix, const FixContext& ctx) {
  out += "{\"type\":\"fix\",\"site\":";
  append_json_string(out, ctx.site);
  out += ",\"id\":";
  append_json_string(out, fix.tag);
  out += ",\"t\":";
  append_json_fixed(out, fix.t, 6);
  out += ",\"x\":";
  append_coord(out, fix.p.x());
  out += ",\"y\":";
  append_coord(out, fix.p.y());
  out += ",\"z\":";
  append_coord(out, fix.p.z());
  fmt::format_to(std::back_inserter(out), ",\"floor\":{},\"zones\":[", ctx.floor);
  for (size_t i = 0; i < ctx.zones.size(); ++i) {
    if (i) out += ',';
    append_json_string(out, ctx.zones[i]);
  }
  out += "],\"cov\":[";
  const int idx[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (int k = 0; k < 6; ++k) {
    if (k) out += ',';
    append_number(out, fix.cov(idx[k][0], idx[k][1]));
  }
  out += "],\"radius\":";
  append_number(out, radius95(fix.cov));
  out += ",\"sigma_z\":";
  append_number(out, std::sqrt(fix.cov(2, 2)));
  out += ",\"method\":";
  append_json_string(out, method_name(fix.method));
  out += ",\"anchors\":[";
  for (size_t i = 0; i < fix.anchors.size(); ++i) {
    if (i) out += ',';
    append_json_string(out, fix.anchors[i]);
  }
  fmt::format_to(std::back_inserter(out), "],\"n_meas\":{},\"residual\":", fix.n_meas);
  append_number(out, fix.residual);
  out += ",\"flags\":";
  append_json_string(out, flags_to_string(fix.flags));
  out += ",\"quality\":";
  append_number(out, fix_quality(fix));
  if (!fix.channel.empty()) append_channel(out, fix.channel);
  out += ",\"latency_ms\":";
  append_number(out, ctx.latency_ms);
  out += ",\"instance\":";
  append_json_string(out, ctx.instance);
  out += '}';
}

std::string fix_json(const Fix& fix, const FixContext& context) {
  std::string s;
  s.reserve(512);
  append_fix_json(s, fix, context);
  return s;
}

}  // namespace rtls::serve
