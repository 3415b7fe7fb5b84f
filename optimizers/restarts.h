// Meta-optimizers, registered like any backend, that run other registered optimizers on the SAME
// Objective, so counts, budget, best point and trace are shared and the result is comparable.
//
// "restarts": independent runs of a local method (option local, default ceres.lm) from seeded
// uniform points in the box until the target, the budget or max_restarts.
// "hybrid": a global method (option global, default pso) on a share of the cost budget (through
// Objective::set_phase_cost_limit), then a local method (option local, default ceres.lm) polishing
// the best point seen, then restarts of the local method from seeded uniform points until the
// target or the budget: the whole budget is spent unless the target is reached.
// Both draw their own seeded points and take no start.
//
// Inner options are passed with the role as prefix: "local.max_num_iterations=50",
// "global.swarm_size=30"; the inner optimizer's own table refuses unknown keys, like any other.
// Inner runs skip verification; the meta run verifies its best point once at the end.
#pragma once

#include <memory>
#include <string>

#include "optimizers/optimizer.h"

namespace pendubench {

struct RestartsOptions {
  std::string local = "ceres.lm";  // the registered local method to restart
  long max_restarts = 0;           // runs of the local method; 0: until target or budget

  static const OptionFields<RestartsOptions>& Fields();
  void Validate() const;  // throws OptionError naming the option
};

struct HybridOptions {
  std::string global = "pso";      // the registered method of the first phase
  std::string local = "ceres.lm";  // the registered method that polishes the best point
  double global_share = 0.5;       // share of the cost budget the global phase may spend, in (0, 1)

  static const OptionFields<HybridOptions>& Fields();
  void Validate() const;  // throws OptionError naming the option
};

class Restarts : public Optimizer {
 public:
  Restarts(RestartsOptions options, const OptionMap& local_options);
  // Needs a cost or wall budget unless max_restarts > 0; the local method's own set-up checks.
  void CheckSetup(const Problem& problem, const Budget& budget) const override;
  long MaxBatchCost(int dimension) const override { return local_->MaxBatchCost(dimension); }

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override;
  RestartsOptions options_;
  std::unique_ptr<Optimizer> local_;
};

class Hybrid : public Optimizer {
 public:
  Hybrid(HybridOptions options, const OptionMap& global_options, const OptionMap& local_options);
  // Needs a cost budget to share; both inner methods' set-up checks.
  void CheckSetup(const Problem& problem, const Budget& budget) const override;
  long MaxBatchCost(int dimension) const override;

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override;
  HybridOptions options_;
  std::unique_ptr<Optimizer> global_, local_;
};

}  // namespace pendubench
