#include "rtls/quality/grid.hpp"

#include <charconv>
#include <cmath>

namespace rtls::quality {
namespace {

std::optional<double> parse_double(std::string_view text) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

/// "a:b:s" or "a".
std::optional<GridAxis> parse_axis(std::string_view text) {
  double part[3] = {0.0, 0.0, 1.0};
  int n = 0;
  while (true) {
    const size_t colon = text.find(':');
    if (n == 3) return std::nullopt;
    const auto v = parse_double(text.substr(0, colon));
    if (!v) return std::nullopt;
    part[n++] = *v;
    if (colon == std::string_view::npos) break;
    text.remove_prefix(colon + 1);
  }
  if (n == 2) return std::nullopt;
  GridAxis axis{part[0], n == 1 ? part[0] : part[1], part[2]};
  if (!axis.valid()) return std::nullopt;
  return axis;
}

}  // namespace

bool GridAxis::valid() const {
  if (!std::isfinite(start) || !std::isfinite(stop) || !std::isfinite(step)) return false;
  if (stop == start) return true;
  return stop > start && step > 0.0 && (stop - start) / step < static_cast<double>(kMaxGridPoints);
}

int GridAxis::count() const {
  if (!valid()) return 0;
  if (stop == start) return 1;
  return static_cast<int>(std::floor((stop - start) / step + 1e-9)) + 1;
}

long long GridSpec::count() const { return static_cast<long long>(x.count()) * y.count() * z.count(); }

std::optional<GridSpec> parse_grid(std::string_view text) {
  GridAxis axes[3] = {{}, {}, {0.0, 0.0, 1.0}};
  int n = 0;
  while (true) {
    const size_t comma = text.find(',');
    if (n == 3) return std::nullopt;
    const auto axis = parse_axis(text.substr(0, comma));
    if (!axis) return std::nullopt;
    axes[n++] = *axis;
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  if (n < 2) return std::nullopt;
  GridSpec grid{axes[0], axes[1], axes[2]};
  if (grid.count() > kMaxGridPoints) return std::nullopt;
  return grid;
}

std::vector<GridPoint> evaluate_grid(const AnchorSet& anchors, const MeasurementView& m, const GridSpec& grid,
                                     const NoiseModel& noise, int dims, double dop_angle_sigma) {
  std::vector<GridPoint> out;
  const long long n = grid.count();
  if (n <= 0 || n > kMaxGridPoints) return out;
  out.reserve(static_cast<size_t>(n));
  const DopUnits units{dop_angle_sigma, noise.tdoa_noise};
  const int nx = grid.x.count(), ny = grid.y.count(), nz = grid.z.count();
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        GridPoint g;
        g.p = {grid.x.value(i), grid.y.value(j), grid.z.value(k)};
        const Crlb bound = crlb(anchors, m, g.p, noise, dims);
        g.status = bound.status;
        g.crlb_rms = bound.rms;
        g.gdop = dop(anchors, m, g.p, dims, units).gdop;
        out.push_back(g);
      }
  return out;
}

}  // namespace rtls::quality
