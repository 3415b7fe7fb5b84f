// Ipopt 3.11.9 on the direct single-shooting form of the steering problem ("ipopt.shooting"):
// variables theta within the box, the four terminal equalities of eq. 8 (q(tf) = qd, q'(tf) = 0)
// as constraints with their exact (dense) Jacobian, a limited-memory Hessian. Objectives:
//   feasibility  zero: Ipopt only seeks a point meeting the terminal equalities; the result is the
//                lowest-ft point seen (like every other optimizer)
//   effort       integral of u^2 over [0, tf] = tf/2 sum A_i^2 (the harmonics are orthogonal over
//                one period), exact with its analytic gradient over (w, A_i)
//   time         tf = 2 pi / w (minimum time; w must be free)
// For effort and time the eps0 target does not stop the solve (it would stop at the first feasible
// point): only the cost and wall budget do. When Ipopt converges the result is its optimum rather
// than the lowest ft seen; success still means verified ft <= eps0 at that point. When it does not,
// the result is the lowest-ft point seen, with Ipopt's status.
//
// Cost: one rollout per constraint evaluation and one derivative rollout (n + 1) per constraint
// Jacobian, each cached by point so Ipopt asking twice at one point is charged once. The objective
// and its gradient are closed-form (no rollout).
//
// Threads: MUMPS (Ipopt's linear solver) is not thread-safe, so a process-wide mutex is held for
// the whole solve: two Ipopt runs in one process run one after the other. OptimizerInfo::serial_only
// tells the runner, so it can schedule Ipopt runs apart instead of blocking its workers on the lock.
#pragma once

#include <string>

#include "optimizers/optimizer.h"

namespace pendubench {

struct IpoptOptions {
  std::string objective = "feasibility";  // feasibility | effort | time (see above)
  double tol = 1e-10;                     // Ipopt's overall (scaled NLP error) tolerance
  double constr_viol_tol = 1e-10;         // max |c_i| at convergence (rad, rad/s)
  int max_iter = 3000;                    // Ipopt iteration limit; the rollout budget normally stops first
  int print_level = 0;                    // Ipopt's console output level (0: silent)
  std::string mu_strategy = "monotone";   // barrier update: monotone (Ipopt's default) or adaptive
  int limited_memory_max_history = 6;     // L-BFGS pairs of the Hessian approximation
  double rank_tol = 1e-6;                 // drop constraints dependent at the start (0: keep all);
                                          // never below the problem's structural rank
                                          // (optimizers/constraint_rank.h)
  // How the L-BFGS term enters the KKT solve. "extended" is cheaper per unit of cost here but solved
  // fewer of the time-to-solution starts (results/performance/README.md): not the default.
  std::string limited_memory_aug_solver = "sherman-morrison";

  static const OptionFields<IpoptOptions>& Fields();
  void Validate() const;  // throws OptionError naming the option
};

class IpoptShooting : public Optimizer {
 public:
  explicit IpoptShooting(IpoptOptions options);
  // The problem must have constraints; effort and time need its closed forms (and time a free tf).
  void CheckSetup(const Problem& problem, const Budget& budget) const override;
  bool takes_start() const override { return true; }
  // One constraint Jacobian past the budget, plus the evaluation of the final iterate.
  long MaxBatchCost(int dimension) const override { return dimension + 2; }

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override;
  IpoptOptions options_;
};

// Ipopt on the multiple-shooting form ("ipopt.multiple_shooting"), for robustness from poor starts:
// the grid's steps are cut into `segments` equal ranges; the variables are theta (within the box)
// and the states s_1..s_{K-1} at the starts of segments 2..K (unbounded); the constraints are the
// continuity of each segment's end with the next start (4 each) and the terminal conditions of
// eq. 8 at the last segment's end without q1'(tf) when the start has zero angular momentum (it is
// then implied: constraint_rank.h), all four otherwise. Exact sparse Jacobian by forward-mode
// autodiff through each segment (d end / d theta and d end / d start), limited-memory Hessian,
// zero objective (feasibility). The initial states come from a single-shooting rollout of the start.
//
// Cost: all segments evaluated once = 1 rollout (one period's steps); their Jacobians = one
// derivative rollout (n + 1) plus 4 rollouts for the 4 extra Jet components of the start states;
// cached by point. The Objective sees the true single-shooting point only through Evaluate: once per
// point whose continuity and terminal errors are all below 1e-6 (so the eps0 target can stop the
// solve) and once for the final iterate. Needs a problem that offers shooting segments.
// Threads: the same process-wide lock as ipopt.shooting.
struct IpoptMultipleShootingOptions {
  int segments = 4;                      // shooting segments K (equal step ranges; 1: single shooting)
  double tol = 1e-10;                    // Ipopt's overall (scaled NLP error) tolerance
  double constr_viol_tol = 1e-10;        // max |c_i| at convergence (rad, rad/s)
  int max_iter = 3000;                   // Ipopt iteration limit; the rollout budget normally stops first
  int print_level = 0;                   // Ipopt's console output level (0: silent)
  std::string mu_strategy = "monotone";  // barrier update: monotone or adaptive
  int limited_memory_max_history = 6;    // L-BFGS pairs of the Hessian approximation
  // How the L-BFGS term enters the KKT solve: "extended" factorises one extended system instead of a
  // Sherman-Morrison update with 2 x history extra solves, each a MUMPS call with a large fixed cost
  // (results/performance/ipopt_profile.md and README.md measure both). The default stays
  // "sherman-morrison", with which the committed comparisons were made, so that their commands give
  // their rows.
  std::string limited_memory_aug_solver = "sherman-morrison";

  static const OptionFields<IpoptMultipleShootingOptions>& Fields();
  void Validate() const;  // throws OptionError naming the option
};

class IpoptMultipleShooting : public Optimizer {
 public:
  explicit IpoptMultipleShooting(IpoptMultipleShootingOptions options);
  // The problem must offer shooting segments (Problem::segments), at most one per integrator step.
  void CheckSetup(const Problem& problem, const Budget& budget) const override;
  bool takes_start() const override { return true; }
  // One Jacobian of all segments past the budget, plus the final evaluation.
  long MaxBatchCost(int dimension) const override;

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override;
  IpoptMultipleShootingOptions options_;
};

}  // namespace pendubench
