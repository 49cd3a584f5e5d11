// The simulated site the tracking tests share: 8 anchors in a 10 × 8 × 3 m room, four high (2.9 m)
// and four low (0.2 m) on alternate corners, as in the UTIL flight arena.
#pragma once

#include "rtls/core/anchor.hpp"

namespace rtls::track::test {

inline AnchorSet room() {
  return AnchorSet({{"0", {0, 0, 0.2}, 0},
                    {"1", {10, 0, 2.9}, 0},
                    {"2", {10, 8, 0.2}, 0},
                    {"3", {0, 8, 2.9}, 0},
                    {"4", {0, 0, 2.9}, 0},
                    {"5", {10, 0, 0.2}, 0},
                    {"6", {10, 8, 2.9}, 0},
                    {"7", {0, 8, 0.2}, 0}});
}

}  // namespace rtls::track::test
