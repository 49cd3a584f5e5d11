// A range measured between two anchors: the input of anchor self-calibration and the output of a
// simulated site survey. Anchors are named by id, not by index, because calibration runs before an
// anchor set (with positions) exists.
#pragma once

#include <string>

namespace rtls {

struct InterAnchorRange {
  std::string a;     ///< id of one anchor
  std::string b;     ///< id of the other anchor (never equal to a)
  double range = 0;  ///< measured distance [m], >= 0
  double sigma = 0;  ///< 1-σ of the range [m]; 0 = not given (the consumer's default applies)
  double t = 0;      ///< time of the measurement [s]; 0 when the file has no t column
};

}  // namespace rtls
