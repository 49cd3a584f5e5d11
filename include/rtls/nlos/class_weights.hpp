// The dissertation's class-based weighting (Algorithms 1 and 2, nlos-identification.md §5), in its
// generalised form. With r measurements of which nl are NLOS and mp multipath, iw = 1/r:
//   w_NLOS = iw·α_N,  w_MP = iw·α_M,  w_LOS = iw·[1 + ((1 − α_N)·nl + (1 − α_M)·mp) / (r − nl − mp)]
// with α_N = 1/(2r), α_M = 1/r by default (Algorithm 2; Algorithm 1 is the case mp = 0). The weights
// sum to 1 whenever there is at least one LOS and one other measurement; all LOS gives the identity
// (weights 1), and no LOS at all gives the NLOS/MP weights alone (never a division by zero). The
// weights multiply the rows of the least-squares system (W A x = W b), so the normal equations see
// w²: an NLOS range of 4 next to three LOS ones counts (1/32 ÷ 31/96)² ≈ 1/107 of one of them. A
// filter gets the same through σ_i = σ · w_max / w_i.
#pragma once

#include <optional>
#include <span>

#include "rtls/nlos/channel_class.hpp"

namespace rtls::nlos {

struct ClassWeighting {
  /// α_N and α_M as multiples of 1/r (defaults 1/2 and 1: α_N = 1/(2r), α_M = 1/r); each in (0, r].
  double nlos_factor = 0.5;
  double mp_factor = 1.0;
};

/// One weight per class in `classes` (out.size() ≥ classes.size()); no allocation.
void class_weights(std::span<const ChannelClass> classes, std::span<double> out,
                   const ClassWeighting& w = {});

}  // namespace rtls::nlos
