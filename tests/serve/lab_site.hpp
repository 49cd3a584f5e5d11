// The lab site the in-process server tests share: five anchors in a 10 × 10 m box at three heights,
// a GN pipeline without a filter (each fix is one exact epoch's solution), and exact range epochs.
#pragma once

#include <string>

#include "rtls/serve/config.hpp"
#include "rtls/serve/wire.hpp"

namespace rtls::test {

inline AnchorSet lab_box() {
  return AnchorSet({{"A0", {0, 0, 0.5}},
                    {"A1", {10, 0, 2.5}},
                    {"A2", {10, 10, 0.5}},
                    {"A3", {0, 10, 2.5}},
                    {"A4", {5, 5, 4.0}}});
}

/// Site "lab" with floors ground (0 m) and first (3 m), listening on an ephemeral loopback port.
inline serve::ServerConfig lab_config(int workers = 2) {
  serve::ServerConfig c;
  c.site.name = "lab";
  c.site.anchors = lab_box();
  c.site.floors = {{"ground", 0.0}, {"first", 3.0}};
  c.listen = "127.0.0.1:0";
  engine::PipelineSpec p;
  p.solver = Method::kGn;
  p.filter.reset();
  c.pipelines = {p};
  c.live.workers = workers;
  return c;
}

/// Exact ranges (σ 1 cm) from p to every anchor of the box.
inline Epoch lab_epoch(const std::string& tag, double t, const Vec3& p) {
  Epoch e;
  e.tag = tag;
  e.t = t;
  const AnchorSet a = lab_box();
  for (int i = 0; i < a.size(); ++i) e.ranges.push_back({i, (p - a.position(i)).norm(), 0.01});
  return e;
}

/// The same epoch as one JSON ingest line (with its newline).
inline std::string lab_line(const std::string& tag, double t, const Vec3& p) {
  return serve::encode_json(lab_epoch(tag, t, p), true, lab_box()) + "\n";
}

}  // namespace rtls::test
