// Precision maps: the CRLB and GDOP of one measurement set over a regular grid of points.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "rtls/quality/dop.hpp"

namespace rtls::quality {

/// start, start + step, … up to stop (inclusive, with a 1e-9·step tolerance). start == stop is one
/// value (any step).
struct GridAxis {
  double start = 0.0;
  double stop = 0.0;
  double step = 1.0;

  bool valid() const;
  int count() const;  ///< 0 if not valid
  double value(int i) const { return start + i * step; }
};

struct GridSpec {
  GridAxis x, y, z;
  long long count() const;
};

/// Most points evaluate_grid accepts (parse_grid refuses larger grids).
inline constexpr long long kMaxGridPoints = 1'000'000;

/// Parses "x0:x1:dx,y0:y1:dy,z0:z1:dz"; an axis may also be a single value ("1.2"); with only two
/// axes z is the single value 0. std::nullopt for malformed text, step ≤ 0 with start < stop,
/// stop < start, or more than kMaxGridPoints points.
std::optional<GridSpec> parse_grid(std::string_view text);

struct GridPoint {
  Vec3 p = Vec3::Zero();
  double crlb_rms = kNaN;  ///< sqrt(tr F⁻¹) with the set's sigmas (m); +∞ where degenerate
  double gdop = kNaN;      ///< GDOP of the set (dop.hpp); +∞ where degenerate
  CrlbStatus status = CrlbStatus::kInvalidInput;
};

/// Evaluates crlb() and dop() at every grid point; x varies fastest, then y, then z. The DOP uses
/// noise.tdoa_noise and dop_angle_sigma (DopUnits). In 2D the grid's z values are the fixed height.
/// An empty vector if the grid is invalid or larger than kMaxGridPoints.
std::vector<GridPoint> evaluate_grid(const AnchorSet& anchors, const MeasurementView& m, const GridSpec& grid,
                                     const NoiseModel& noise, int dims = 3, double dop_angle_sigma = 1.0);

}  // namespace rtls::quality
