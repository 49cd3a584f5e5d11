#include "rtls/solve/result.hpp"

namespace rtls {

const char* status_name(SolveStatus s) {
  switch (s) {
    case SolveStatus::kOk:
      return "ok";
    case SolveStatus::kTooFewMeasurements:
      return "too_few_measurements";
    case SolveStatus::kTooManyMeasurements:
      return "too_many_measurements";
    case SolveStatus::kDegenerateGeometry:
      return "degenerate_geometry";
    case SolveStatus::kNoSolution:
      return "no_solution";
    case SolveStatus::kNoConvergence:
      return "no_convergence";
    case SolveStatus::kInvalidInput:
      return "invalid_input";
    case SolveStatus::kUnsupported:
      return "unsupported";
  }
  return "unknown";
}

}  // namespace rtls
