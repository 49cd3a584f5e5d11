// One-shot positioning of a stream of epochs: each epoch is solved by one method and becomes a Fix
// (with covariance and provenance) or a counted, explained failure.
#pragma once

#include <array>
#include <functional>
#include <span>
#include <string>

#include "rtls/core/anchor.hpp"
#include "rtls/core/fix.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/solve/options.hpp"
#include "rtls/solve/result.hpp"

namespace rtls::engine {

/// The Fix of a successful result: provenance from the epoch and the used bits.
Fix make_fix(const Epoch& epoch, const SolveResult& result, Method method, const AnchorSet& anchors);

struct SolveFailure {
  double t = 0.0;
  std::string tag;
  SolveStatus status = SolveStatus::kInvalidInput;
  std::string message;  ///< the solver's message, plus the unobservable direction when there is one
};

struct OneShotStats {
  int epochs = 0;
  int fixes = 0;
  std::array<int, 8> failures_by_status{};  ///< indexed by SolveStatus
  int failures() const;
  std::string summary() const;
};

/// Solves one epoch, counted in `stats`: its fix or failure goes to the callback (streaming use).
void solve_epoch(const Epoch& epoch, const AnchorSet& anchors, Method method, const SolveOptions& options,
                 OneShotStats& stats, const std::function<void(const Fix&)>& on_fix,
                 const std::function<void(const SolveFailure&)>& on_failure);

/// Solves every epoch; fixes and failures go to the callbacks in epoch order.
OneShotStats solve_epochs(std::span<const Epoch> epochs, const AnchorSet& anchors, Method method,
                          const SolveOptions& options, const std::function<void(const Fix&)>& on_fix,
                          const std::function<void(const SolveFailure&)>& on_failure);

}  // namespace rtls::engine
