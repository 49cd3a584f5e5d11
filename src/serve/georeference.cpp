#include "rtls/serve/georeference.hpp"

#include <fmt/format.h>
#include <proj.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

namespace rtls::serve {

struct Georeference::Impl {
  PJ_CONTEXT* ctx = nullptr;
  PJ* pj =
      nullptr;  ///< forward: (east, north, up) of the topocentric frame, or the CRS's (x, y, z), to lon/lat/h
  double sin_b = 1.0, cos_b = 0.0;
  std::mutex mutex;
  ~Impl() {
    if (pj != nullptr) proj_destroy(pj);
    if (ctx != nullptr) proj_context_destroy(ctx);
  }
};

namespace {

std::string proj_error(PJ_CONTEXT* ctx) { return proj_context_errno_string(ctx, proj_context_errno(ctx)); }

}  // namespace

Georeference::Georeference(const GeoreferenceSpec& spec) : spec_(spec), impl_(std::make_unique<Impl>()) {
  if (!std::isfinite(spec.x_bearing))
    throw std::invalid_argument("x_bearing must be a finite angle in degrees");
  const double b = spec.x_bearing * M_PI / 180.0;
  impl_->sin_b = std::sin(b);
  impl_->cos_b = std::cos(b);
  impl_->ctx = proj_context_create();
  if (impl_->ctx == nullptr) throw std::runtime_error("PROJ: cannot create a context");
  // Network access for grids is off by default in PROJ; keep it so (no internet in deployments).
  proj_context_set_enable_network(impl_->ctx, 0);
  if (spec.kind == GeoreferenceSpec::Kind::kTopocentric) {
    if (!(std::abs(spec.lat) <= 90.0))
      throw std::invalid_argument(fmt::format("lat {} is not in [-90, 90]", spec.lat));
    if (!(std::abs(spec.lon) <= 180.0))
      throw std::invalid_argument(fmt::format("lon {} is not in [-180, 180]", spec.lon));
    if (!std::isfinite(spec.height)) throw std::invalid_argument("height must be finite");
    const std::string pipeline = fmt::format(
        "+proj=pipeline +step +inv +proj=topocentric +ellps=WGS84 +lat_0={:.12f} +lon_0={:.12f} +h_0={:.6f} "
        "+step +inv +proj=cart +ellps=WGS84 +step +proj=unitconvert +xy_in=rad +xy_out=deg",
        spec.lat, spec.lon, spec.height);
    impl_->pj = proj_create(impl_->ctx, pipeline.c_str());
    if (impl_->pj == nullptr)
      throw std::runtime_error("PROJ topocentric pipeline: " + proj_error(impl_->ctx));
  } else if (spec.kind == GeoreferenceSpec::Kind::kProjected) {
    if (!spec.origin.allFinite()) throw std::invalid_argument("origin must be finite");
    PJ* raw = proj_create_crs_to_crs(impl_->ctx, spec.crs.c_str(), "EPSG:4326", nullptr);
    if (raw == nullptr)
      throw std::invalid_argument(fmt::format("unknown CRS '{}': {}", spec.crs, proj_error(impl_->ctx)));
    // EPSG:4326 is latitude first; normalised, PROJ takes and gives (x = lon, y = lat) like GeoJSON.
    impl_->pj = proj_normalize_for_visualization(impl_->ctx, raw);
    proj_destroy(raw);
    if (impl_->pj == nullptr) throw std::runtime_error("PROJ: " + proj_error(impl_->ctx));
  } else {
    throw std::invalid_argument("no georeference given");
  }
}

Georeference::~Georeference() = default;

Geodetic Georeference::to_wgs84(const Vec3& site) const {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (!site.allFinite()) return {kNaN, kNaN, kNaN};
  // Site (x, y) to the frame's (east, north): +x points along the bearing, +y 90° to its left.
  const double e = site.x() * impl_->sin_b - site.y() * impl_->cos_b;
  const double n = site.x() * impl_->cos_b + site.y() * impl_->sin_b;
  PJ_COORD c;
  if (spec_.kind == GeoreferenceSpec::Kind::kTopocentric)
    c = proj_coord(e, n, site.z(), 0.0);
  else
    c = proj_coord(spec_.origin.x() + e, spec_.origin.y() + n, spec_.origin.z() + site.z(), 0.0);
  std::lock_guard lock(impl_->mutex);
  const PJ_COORD g = proj_trans(impl_->pj, PJ_FWD, c);
  if (g.v[0] == HUGE_VAL) return {kNaN, kNaN, kNaN};
  return {g.v[0], g.v[1], g.v[2]};
}

Vec3 Georeference::from_wgs84(const Geodetic& g) const {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (!std::isfinite(g.lon) || !std::isfinite(g.lat) || !std::isfinite(g.height)) return Vec3::Constant(kNaN);
  PJ_COORD c;
  {
    std::lock_guard lock(impl_->mutex);
    c = proj_trans(impl_->pj, PJ_INV, proj_coord(g.lon, g.lat, g.height, 0.0));
  }
  if (c.v[0] == HUGE_VAL) return Vec3::Constant(kNaN);
  double e = c.v[0], n = c.v[1], u = c.v[2];
  if (spec_.kind == GeoreferenceSpec::Kind::kProjected) {
    e -= spec_.origin.x();
    n -= spec_.origin.y();
    u -= spec_.origin.z();
  }
  // The inverse of the rotation in to_wgs84.
  return {e * impl_->sin_b + n * impl_->cos_b, -e * impl_->cos_b + n * impl_->sin_b, u};
}

}  // namespace rtls::serve
