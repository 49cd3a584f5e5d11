#include "rtls/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "rtls/core/constants.hpp"

namespace rtls::sim {

namespace {

void add_legs(std::vector<double>& ts, std::vector<Vec3>& ps, const std::vector<Vec3>& points, double speed,
              bool loop, double duration) {
  ts.push_back(0.0);
  ps.push_back(points.front());
  if (points.size() < 2) return;
  const double v = speed > 0.0 ? speed : 1.0;
  double length = 0.0;  // a loop over points that do not move would never reach the duration
  for (size_t k = 1; k < points.size(); ++k) length += (points[k] - points[k - 1]).norm();
  if (length < 1e-6) loop = false;
  size_t i = 1;
  while (true) {
    const Vec3& next = points[i];
    const double leg = (next - ps.back()).norm();
    ts.push_back(ts.back() + std::max(leg / v, 1e-9));
    ps.push_back(next);
    if (++i == points.size()) {
      if (!loop || ts.back() > duration) break;
      i = 0;
    }
  }
}

}  // namespace

Trajectory::Trajectory(const TrajectorySpec& s, const std::vector<double>& floors, double duration,
                       uint64_t seed) {
  if (s.points.empty()) throw std::invalid_argument("trajectory without points");
  switch (s.kind) {
    case TrajectoryKind::kStatic: {
      const double dwell = s.dwell > 0.0 ? s.dwell : duration;
      double t = 0.0;
      for (const Vec3& p : s.points) {
        t_.push_back(t);
        p_.push_back(p);
        t += dwell;
        t_.push_back(t - 1e-9);
        p_.push_back(p);
      }
      break;
    }
    case TrajectoryKind::kWaypoints:
      add_legs(t_, p_, s.points, s.speed, s.loop, duration);
      break;
    case TrajectoryKind::kStairs: {
      std::vector<Vec3> pts;
      for (const Vec3& q : s.points) {
        const int f = static_cast<int>(std::lround(q.z()));
        if (f < 0 || f >= static_cast<int>(floors.size()))
          throw std::invalid_argument("stairs: floor out of range");
        pts.emplace_back(q.x(), q.y(), floors[static_cast<size_t>(f)] + s.tag_height);
      }
      add_legs(t_, p_, pts, s.speed, s.loop, duration);
      break;
    }
    case TrajectoryKind::kRandomWalk: {
      std::mt19937_64 rng(seed);
      std::normal_distribution<double> turn(0.0, 1.0);
      const double dt = 0.05;
      Vec3 p = s.points.front();
      double heading = 0.0;
      for (double t = 0.0; t <= duration + dt; t += dt) {
        t_.push_back(t);
        p_.push_back(p);
        heading += s.turn_sigma * std::sqrt(dt) * turn(rng);
        Vec3 next = p + s.speed * dt * Vec3(std::cos(heading), std::sin(heading), 0.0);
        for (int k = 0; k < 2; ++k) {  // reflect at the bounds
          if (next(k) < s.bounds_min(k) || next(k) > s.bounds_max(k)) {
            heading = k == 0 ? kPi - heading : -heading;
            next(k) = std::clamp(next(k), s.bounds_min(k), s.bounds_max(k));
          }
        }
        p = next;
      }
      break;
    }
  }
}

Vec3 Trajectory::position(double t) const {
  if (t <= t_.front()) return p_.front();
  if (t >= t_.back()) return p_.back();
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  const size_t j = static_cast<size_t>(it - t_.begin());
  const double a = (t - t_[j - 1]) / (t_[j] - t_[j - 1]);
  return p_[j - 1] + a * (p_[j] - p_[j - 1]);
}

Vec2 Trajectory::heading(double t, double fallback) const {
  const double h = 0.05;
  const Vec3 d = position(t + h) - position(t - h);
  const Vec2 v(d.x(), d.y());
  if (v.norm() < 1e-6) return {std::cos(fallback), std::sin(fallback)};
  return v.normalized();
}

Vec2 body_axis(const Vec3& tag, const Vec2& heading, const CarrierSpec& c) {
  return Vec2(tag.x(), tag.y()) - c.offset * heading;
}

}  // namespace rtls::sim
