// The paper's particle swarm (Section 3.3, eq. 18), written to the paper: inertia-weight PSO,
//   v <- gamma v + C1 r1 (b_k - x) + C2 r2 (g - x),   x <- x + v,
// r1 and r2 uniform in [0, 1] per dimension, velocities zero at the start (Step 1), stop when
// ft(g) < eps0 (Step 3). What the paper leaves open is an option with a stated default.
#pragma once

#include <string>

#include "optimizers/optimizer.h"

namespace pendubench {

struct PaperPsoOptions {
  int swarm_size = 40;             // N particles (not given by the paper; ours)
  double inertia = 0.5;            // gamma (eq. 23)
  double c1 = 2.8;                 // cognitive coefficient C1 (eq. 23)
  double c2 = 1.3;                 // social coefficient C2 (eq. 23)
  std::string boundary = "clamp";  // clamp: x to the box, that velocity component to 0; reflect:
                                   // mirror x and reverse v; redraw: new uniform x, v = 0
  double velocity_limit = 0;       // |v_j| <= limit * (upper_j - lower_j); 0: no limit (the paper has none)
  long max_generations = 0;        // 0: only the budget and eps0 stop the swarm

  static const OptionFields<PaperPsoOptions>& Fields();
  void Validate() const;  // throws OptionError naming the option
};

class PaperPso : public Optimizer {
 public:
  explicit PaperPso(PaperPsoOptions options);
  long MaxBatchCost(int) const override { return options_.swarm_size; }

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override;
  PaperPsoOptions options_;
};

}  // namespace pendubench
