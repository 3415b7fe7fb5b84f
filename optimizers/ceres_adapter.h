// Ceres Solver 2.1 trust-region least squares on the residual vector: minimises 1/2 |r|^2, so
// ft = |r|^2 (the Cholesky form of eq. 19), with the exact Jacobian the Problem computes (forward-mode
// autodiff through the rollout for the Pendubot). "ceres.lm": Levenberg-Marquardt; "ceres.dogleg":
// Powell's dogleg. Bounds are Ceres parameter bounds (its steps are projected onto the box).
//
// "ceres.lm.multiple_shooting": Levenberg-Marquardt on the multiple-shooting equalities of
// optimizers/multiple_shooting.h (theta and the segment start states as variables, the dense
// Jacobian): the zero-residual least-squares form of what ipopt.multiple_shooting solves, without an
// interior-point method's fixed cost per call (results/performance/time_to_solution measures both).
// theta's box bounds it, but for the phases (Problem::periods): they move freely and every
// evaluation wraps them into the box, so a phase's bound is never where a solve stalls.
//
// Cost: each trial step is one rollout (residuals only); each accepted step adds one derivative
// rollout (n + 1; in the multiple-shooting form n + 1 + S, as Objective::Segments counts it). The cost function refuses
// to evaluate once objective.Stop(), and an iteration callback ends the solve, so a run overshoots its budget by at
// most one Jacobian.
#pragma once

#include <string>

#include "optimizers/optimizer.h"

namespace pendubench {

struct CeresOptions {
  int max_num_iterations = 10000;            // Ceres iteration limit; the rollout budget normally stops first
  double function_tolerance = 1e-16;         // |d cost| / cost below this: converged
  double gradient_tolerance = 1e-20;         // max-norm of the projected gradient below this: converged
  double parameter_tolerance = 1e-14;        // |step| / (|x| + tol) below this: converged
  double initial_trust_region_radius = 1e4;  // Ceres' default
  std::string linear_solver = "dense_qr";    // the dense systems are tiny (4 x n)
  int segments = 4;                          // multiple-shooting form only: shooting segments K

  // The options of the single-shooting form, or of the multiple-shooting form (with segments).
  static const OptionFields<CeresOptions>& Fields(bool multiple_shooting = false);
  void Validate(const std::string& who) const;  // throws OptionError naming the option
};

class CeresOptimizer : public Optimizer {
 public:
  enum class Strategy { kLevenbergMarquardt, kDogleg };
  enum class Form { kSingleShooting, kMultipleShooting };
  CeresOptimizer(Strategy strategy, Form form, CeresOptions options);
  // The multiple-shooting form needs a problem that offers shooting segments, at most one per step.
  void CheckSetup(const Problem& problem, const Budget& budget) const override;
  bool takes_start() const override { return true; }
  long MaxBatchCost(int dimension) const override;

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override;
  Strategy strategy_;
  Form form_;
  CeresOptions options_;
};

}  // namespace pendubench
