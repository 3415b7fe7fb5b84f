// The reference polish: a point the fast model calls good but the verification misses eps0 at
// takes damped, box-held Gauss-Newton steps on the terminal conditions c = (q(tf) - qd, q'(tf)),
// with c taken from the reference (the verification's report of the point) and the Jacobian from
// the fast model (Problem::ConstraintJacobian, forward mode through the rollout).
//
// Each step solves J dtheta = -c in the least-norm sense over the problem's independent rows
// (dtheta = -J^T (J J^T + lambda I)^-1 c, lambda a relative 1e-12 for the rank), takes the step
// projected onto the box, verifies the new point and keeps it when the reference ft fell, halving
// the step up to kMaxHalvings times otherwise; at most kMaxSteps steps, stopping at the first
// verified success. A point whose reference |c| exceeds kReach is left alone: there the fast
// Jacobian is as wrong as the fast value and the step diverges.
//
// Cost, charged to the Objective: a Jacobian as a derivative rollout (n + 1 rollouts, times the
// rollout weight), a verification as Objective::kReferenceSolveCost base rollouts.
#pragma once

#include <span>
#include <vector>

#include "core/objective.h"

namespace pendubench {

struct PolishOutcome {
  bool tried = false;    // the point was within reach and had reference terminal conditions
  bool success = false;  // the polished point is a verified success
  int steps = 0;         // accepted Gauss-Newton steps
  int jacobians = 0;
  int verifications = 0;
  long cost = 0;              // what it charged the Objective, in base rollouts
  std::vector<double> theta;  // the polished point (the given one when no step was accepted)
  TerminalReport report;      // its verification
};

namespace polish {
inline constexpr int kMaxSteps = 4;
inline constexpr int kMaxHalvings = 3;
inline constexpr double kReach = 0.1;
}  // namespace polish

// Polishes theta, whose verification is `report`, through the objective (which is charged).
PolishOutcome PolishOnReference(Objective& objective, std::span<const double> theta, const TerminalReport& report);

}  // namespace pendubench
