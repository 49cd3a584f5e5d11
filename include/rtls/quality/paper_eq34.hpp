// The TDOA Fisher information as printed in eq. (34) of Yang, Li, Pedrycz, "Performance Evaluation of
// Three-Dimensional UWB Real-Time Locating Auto-Positioning System for Fire Rescue" (IASC 2023):
//
//   F_paper = Jᵀ J / (2σ²),   J rows (u_i − u_ref)ᵀ for every anchor i ≠ ref,
//
// i.e. the differences treated as independent with variance 2σ² (σ per arrival). It ignores the
// correlation the common reference creates, Q = σ²(I + 11ᵀ); its inverse is therefore NOT a lower
// bound (it is too small or too large depending on geometry and on the reference anchor).
// For comparison and documentation only (docs/crlb.md); use fisher_information / crlb.
#pragma once

#include "rtls/core/anchor.hpp"
#include "rtls/core/types.hpp"

namespace rtls::quality {

/// NaN matrix when ref_index is out of range, sigma_per_arrival ≤ 0 or p coincides with an anchor.
Mat3 tdoa_fim_paper_eq34(const AnchorSet& anchors, int ref_index, const Vec3& p, double sigma_per_arrival);

}  // namespace rtls::quality
