// The fix and alert JSON of docs/server.md, shared by WebSocket, MQTT and REST. Written by hand with
// fmt (it runs once per fix on the worker threads); non-finite numbers become null.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "rtls/core/fix.hpp"
#include "rtls/serve/text.hpp"

namespace rtls::serve {

/// Horizontal 95 % confidence radius from the xy block of the covariance: 2.4477·√λmax, m.
double radius95(const Mat3& cov);
/// A quality figure in [0, 1]: 1 / (1 + (radius95 / 0.3 m)²), halved for a fix flagged weak geometry,
/// high residual, coasted, diverged or gate open.
double fix_quality(const Fix& fix);

struct FixContext {
  std::string_view site;
  std::string_view instance;
  int floor = -1;
  double latency_ms = 0.0;
  std::span<const std::string_view> zones{};  ///< names of the zones the tag is in ("zones": [...])
};

/// Appends the fix object (no newline).
void append_fix_json(std::string& out, const Fix& fix, const FixContext& context);
std::string fix_json(const Fix& fix, const FixContext& context);

}  // namespace rtls::serve
