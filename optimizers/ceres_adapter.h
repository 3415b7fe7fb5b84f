// Ceres Solver 2.1 trust-region least squares on the residual vector: minimises 1/2 |r|^2, so
// ft = |r|^2 (the Cholesky form of eq. 19), with the exact Jacobian the Problem computes (forward-mode
// autodiff through the rollout for the Pendubot). "ceres.lm": Levenberg-Marquardt; "ceres.dogleg":
// Powell's dogleg. Bounds are Ceres parameter bounds (its steps are projected onto the box).
//
// Cost: each trial step is one rollout (residuals only); each accepted step adds one derivative
// rollout (n + 1). The cost function refuses to evaluate once objective.Stop(), and an iteration
// callback ends the solve, so a run overshoots its budget by at most one Jacobian.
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

  static const OptionFields<CeresOptions>& Fields();
  void Validate(const std::string& who) const;  // throws OptionError naming the option
};

class CeresOptimizer : public Optimizer {
 public:
  enum class Strategy { kLevenbergMarquardt, kDogleg };
  CeresOptimizer(Strategy strategy, CeresOptions options);
  bool takes_start() const override { return true; }

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override;
  Strategy strategy_;
  CeresOptions options_;
};

}  // namespace pendubench
