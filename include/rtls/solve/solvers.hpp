// One-shot position solvers. Every function has the same contract:
//   SolveResult solve_xxx(const AnchorSet&, const MeasurementView&, const SolveOptions&)
// It never throws; failures come back as a SolveStatus with a message. On success p is the position,
// cov its covariance from the noise model at p (evaluate_point), and flags say how the fix was made.
// options.fixed_height switches to the 2D mode (x, y estimated, z = the given height).
//
// Which measurements each takes:
//   trilateration, ls, ls-centred, wls : ranges (exactly three are used by trilateration, the rest pick the
//   root) chan, tdoa-closed                  : TDOAs sharing one reference anchor A aoa-midpoint (2 sensors),
//   aoa-ls   : AoAs gn, lm, robust, hybrid             : any mix of ranges, TDOAs and AoAs
#pragma once

#include "rtls/core/anchor.hpp"
#include "rtls/core/fix.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/solve/options.hpp"
#include "rtls/solve/result.hpp"

namespace rtls {

SolveResult solve_trilateration(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_ls(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_ls_centred(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_wls(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_chan(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_tdoa_closed(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_aoa_midpoint(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_aoa_ls(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_gn(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_lm(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_robust(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
SolveResult solve_hybrid(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);
/// Robust fits to all anchors, all but one and all but two, scored over every measurement (MSAC, 3σ);
/// the best hypothesis' inliers refitted. The (re)start of a track (src/solve/consensus.cpp).
SolveResult solve_consensus(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);

/// Dispatches on the method.
SolveResult solve(Method method, const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);

/// A starting point for the iterative solvers from the closed forms that fit the measurements
/// (ls for ranges, chan / tdoa-closed for TDOAs, aoa-ls for AoAs), else the anchors' centroid.
Vec3 initial_guess(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o);

}  // namespace rtls
