// TDOAs against one common reference anchor, in the form the closed-form TDOA solvers use
// (tdoa-wls-crlb-autopositioning.md §3). With a_1 the reference, d_{i,1} = ddiff(A = ref, B = i)
// = ‖p − a_i‖ − ‖p − a_1‖ and r_1 = ‖p − a_1‖, every difference gives one linear equation
//   (a_i − a_1)ᵀ (p − a_1) + d_{i,1} r_1 = ½ (‖a_i − a_1‖² − d_{i,1}²)                    (TC-1)
// (coordinates relative to the reference anchor). In 2D mode z = H is moved to the right-hand side.
//
// The minimal-case closed form (§3.4): p(r_1) = p0 − p1·r_1 from the linear rows, then ‖p − a_1‖ = r_1
// gives (p1ᵀp1 − 1) r_1² − 2 p1ᵀp0 r_1 + ‖p0‖² (+ (H − z_1)² in 2D) = 0. With more differences than
// unknowns p0, p1 are the Q-weighted least-squares solutions of the same rows (G p = h − g r_1), so all
// differences are used and the minimal case is the special case of an exactly determined system.
#pragma once

#include <array>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/solve/options.hpp"
#include "rtls/solve/result.hpp"

namespace rtls::tdoa {

struct ReferencedTdoas {
  SolveStatus status = SolveStatus::kOk;
  const char* message = "";
  int reference = -1;          ///< anchor index of the common reference A
  Vec3 origin = Vec3::Zero();  ///< its position; `rel` and the solution are relative to it
  int n = 0;                   ///< number of differences (M − 1)
  int dims = 3;                ///< 3, or 2 in the fixed-height mode
  double height = 0.0;         ///< 2D mode: H − z_ref
  RowsMat<3> rel;              ///< a_i − a_ref (3D), one row per difference
  RowsVec d;                   ///< measured d_{i,1}
  RowsVec h;                   ///< ½(‖a_i − a_ref‖² − d²) [− (z_i − z_ref)·height in 2D]
  RowsSquare q;                ///< noise covariance of d (models::noise_covariance)
};

/// Validates the epoch's TDOAs (common reference anchor_a, distinct anchor_b, enough of them for
/// `min_differences`) and fills `out`. Other measurement kinds in the view are ignored. On failure
/// out.status / out.message say why.
void reference_tdoas(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o,
                     int min_differences, ReferencedTdoas& out);

/// The view of the TDOAs alone (what the TDOA solvers evaluate their fix on).
inline MeasurementView tdoas_only(const MeasurementView& m) { return {{}, m.tdoas, {}}; }

struct ClosedFormRoot {
  double r1 = kNaN;         ///< range to the reference anchor
  Vec3 p = nan_vec3();      ///< absolute position
  bool admissible = false;  ///< r_1 > 0 and r_1 + d_{i,1} ≥ 0 for every i (to 3σ of d)
};

struct ClosedForm {
  SolveStatus status = SolveStatus::kOk;
  const char* message = "";
  int roots = 0;  ///< 0, 1 (double root / linear case) or 2
  std::array<ClosedFormRoot, 2> root;
  bool clamped = false;  ///< a negative discriminant (noise) was clamped to 0
};

/// Both roots of the quadratic in r_1. Needs sys.n ≥ sys.dims.
ClosedForm closed_form_roots(const ReferencedTdoas& sys);

/// solve_tdoa_closed on an already referenced system (chan's fallback uses it).
SolveResult solve_closed_form(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o,
                              const ReferencedTdoas& sys);

}  // namespace rtls::tdoa
