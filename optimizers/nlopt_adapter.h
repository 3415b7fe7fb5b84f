// NLopt 2.7.1 through its C++ API: box-constrained globals (DIRECT-L, CRS2, ISRES, ESCH, MLSL),
// derivative-free locals (BOBYQA, Sbplx, COBYLA, Nelder-Mead), gradient locals (SLSQP, MMA,
// L-BFGS) on the exact gradient 2 J^T r of ft = |r|^2, and the equality-constrained form
// min ft s.t. c(theta) = 0 (the Pendubot's terminal conditions, eq. 8) for ISRES, COBYLA, SLSQP
// and AUGLAG. Registered as "nlopt.<algorithm>" and "nlopt.<algorithm>.eq".
//
// Budget: maxeval is set from the Objective's remaining cost (divided by the cost of one NLopt
// evaluation: n + 1 when it takes a Jacobian), and every callback checks objective.Stop() first and
// force-stops NLopt, so a run overshoots by at most one Jacobian (n + 1), the default MaxBatchCost.
//
// Random numbers: nlopt::srand(seed) is called on the solving thread just before each solve.
// NLopt 2.7 keeps its Mersenne Twister state and its "seeded" flag in thread-local storage
// (src/util/mt19937ar.c and src/api/general.c declare them THREADLOCAL; Debian's libnlopt.so.0
// has the TLS segment: .tdata 4 bytes + .tbss 2532 bytes, the 624-word state and its flags), so
// concurrent solves on different threads stay deterministic per seed. A thread that never calls
// srand is seeded from the clock by NLopt, which is why every solve seeds.
#pragma once

#include <string>

#include "optimizers/optimizer.h"

namespace pendubench {

// The problem NLopt is given.
enum class NloptForm {
  kBox,       // min ft over the box
  kEquality,  // min (ft or 0) over the box subject to c(theta) = 0
};

// One option struct for every NLopt algorithm; each algorithm registers only the fields it uses.
struct NloptOptions {
  double xtol_rel = 0;                // stop when a step changes theta by less than this, relatively; 0 = off
  double ftol_rel = 0;                // stop when ft changes by less than this, relatively; 0 = off
  double initial_step = 0;            // first step as a fraction of each box width; 0 = NLopt's heuristic
  int population = 0;                 // population / samples per iteration; 0 = NLopt's default
  std::string local_algorithm;        // subsolver of MLSL and AUGLAG ("ln_bobyqa", "ld_lbfgs", ...)
  double local_xtol_rel = 1e-10;      // the subsolver's xtol_rel
  double local_ftol_rel = 0;          // the subsolver's ftol_rel; 0 = off
  long local_maxeval = 0;             // evaluations per subsolver run; 0 = only the overall budget
  double constraint_tol = 1e-8;       // |c_i| accepted as feasible, per terminal condition (equality form)
  std::string objective = "fitness";  // equality form: "fitness" (min ft s.t. c = 0) or "zero"
                                      // (feasibility only: half the rollouts; ft is still recorded)
  // Equality form: drop a constraint whose gradient at the start lies within this relative distance
  // of the span of the earlier ones' (one Jacobian, charged); 0 = keep all. On the Pendubot the four
  // terminal conditions have rank 3 everywhere: the torque has zero mean over its one period, so the
  // angular momentum about joint 1, M11(q2) dq1 + M12(q2) dq2, is zero at tf for every theta. SQP
  // methods need independent constraint gradients (LICQ), so SLSQP drops dq2(tf) by default
  // (dq1(tf) = 0 and zero angular momentum imply it).
  double rank_tol = 0;

  // Throws OptionError naming the option. `who` is the optimizer's name.
  void Validate(const std::string& who) const;
};

class NloptOptimizer : public Optimizer {
 public:
  // algorithm: an nlopt::algorithm value (kept an int so this header does not need nlopt.hpp).
  NloptOptimizer(std::string name, int algorithm, NloptForm form, bool local, NloptOptions options);
  // CRS2's population must be at least n + 1.
  void CheckSetup(const Problem& problem, const Budget& budget) const override;
  bool takes_start() const override { return local_; }

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override;
  std::string name_;
  int algorithm_;
  NloptForm form_;
  bool local_;  // starts from RunContext::start rather than sampling the box
  NloptOptions options_;
};

}  // namespace pendubench
