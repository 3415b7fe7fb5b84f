// The fast integrator's fidelity: how many fixed steps of DefaultScheme (core/rollout.h) a case's
// rollout takes over [0, tf]. Chosen by the project from an error measured against the reference,
// unless the case file sets [integrator] steps (an explicit override).
//
// The automatic choice (ChooseFidelity):
//   1. Calibration points: kScreened seeded points of the controller's box (the period 2 pi / w
//      uniform, every other parameter uniform), of which the kPoints with the least |c|^2 (the
//      terminal conditions at equal weight, by the fast model at the base steps) are kept: points
//      near a rest at the target, where a false target would sit. Uniform points of the box are
//      the wrong sample: at full amplitudes a chain's motion is violent and the fast model's error
//      there (1e-2 to 1e1 rad on three links at 240 steps) says nothing of its error near solutions.
//   2. Each point's terminal state by the reference the verification reports (CVODES Adams-Moulton
//      at the case's tolerances).
//   3. The first rung of kLadder (multiples of kBaseSteps) whose fast terminal state agrees with the
//      reference to within kTolerance (rad and rad/s, every joint) at kQuantilePercent of the
//      calibration points. Not at all of them: among near-target points of a random sample some
//      are violent motions that end near the target by chance, where no affordable step count
//      agrees with the reference; the run's refinement (below) answers for the solutions that need
//      more. When no rung agrees (FidelityChoice::met false), the base steps: the sample is of such
//      motions, not of the solutions' (on 240 random arms the 11 unmet ones, run at the last rung,
//      24 base rollouts each, solved none, 4 of which a fixed 80 steps solved), and the run refines.
// Then, during a run: a target check whose point the reference rejects with the fast and reference
// terminal states apart by more than Objective::kRefineTolerance moves the run to twice the steps
// (Problem::Refined), up to kMaxRefinedSteps; an explicit [integrator] steps is never refined.
// The choice depends only on the case's numbers (model, start, target, controller, tolerances), so
// the same case gets the same steps on every machine and thread count; it is cached per case.
//
// Cost: budgets count rollouts at the base fidelity. A rollout at s steps counts
// RolloutWeight(s) = ceil(s / kBaseSteps) base rollouts (a Jacobian n + 1 times that), so a budget
// buys the same integration work at every fidelity (core/objective.h).
#pragma once

#include <array>
#include <limits>
#include <string>

#include "core/case.h"

namespace pendubench {

struct FidelityChoice {
  int steps = IntegratorSettings::kBaseSteps;  // the fast integrator's steps over [0, tf]
  bool automatic = true;                       // false: the case file's [integrator] steps
  bool met = true;  // a rung met kTolerance (always true for an explicit value); false: kBaseSteps
  int points = 0;   // calibration points measured (0 for an explicit value)
  double error = std::numeric_limits<double>::quiet_NaN();       // the quantile's error (unmet: at the last rung)
  double base_error = std::numeric_limits<double>::quiet_NaN();  // ... at kBaseSteps
  int refinements = 0;  // doublings by the Objective after false targets (Problem::Refined)
  int weight() const;   // RolloutWeight(steps)
  // One line: "240 steps (automatic: error 3.1e-08 against the reference at 16 calibration points;
  // 2.2e-04 at 80; a rollout counts 3)" or "240 steps (case file [integrator] steps; a rollout counts 3)".
  std::string Describe() const;
};

namespace fidelity {
inline constexpr int kScreened = 256;
inline constexpr int kPoints = 16;
inline constexpr double kTolerance = 1e-7;
inline constexpr int kQuantilePercent = 75;
inline constexpr std::array<int, 9> kLadder{1, 2, 3, 4, 6, 8, 12, 16, 24};    // times kBaseSteps
inline constexpr int kMaxRefinedSteps = 32 * IntegratorSettings::kBaseSteps;  // refinement's last rung
}  // namespace fidelity

// A rollout's cost in base rollouts at `steps` steps: ceil(steps / kBaseSteps), at least 1.
int RolloutWeight(int steps);

// The case's fidelity: its [integrator] steps when set, else the automatic choice above. Thread-safe;
// the automatic choice is computed once per distinct case and then served from a cache.
FidelityChoice ChooseFidelity(const Case& c);

}  // namespace pendubench
