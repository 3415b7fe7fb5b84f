// "portfolio": the default for a researcher who wants a steering torque, and a strong baseline for
// every comparison. It spends the budget on what the comparison shows works: short local solves of
// the equality-constrained formulations (the terminal conditions of eq. 8 as constraints), each from a
// new start of a seeded space-filling sequence, cycling through a list of methods, until the eps0
// target (a verified success is decided by the run contract as for every method) or the budget.
//
// The choices, each an option:
//   methods        the local methods cycled through, cheapest first: NLopt's SLSQP on the constraints
//                  (the cheapest per solve where it succeeds), then Ipopt on multiple shooting (more
//                  robust from poor starts, dearer per rollout; results/comparison/all measures both).
//   attempt_cost   the cost one attempt may spend (Objective::set_phase_cost_limit): a solve that has
//                  not converged by then is rarely converging to a solution; the next start is cheaper.
//   amplitude_floor  starts keep every amplitude (parameters named A...) at least this fraction of its
//                  bound away from zero, with a seeded sign: the low-energy basin of the fitness (all
//                  amplitudes near zero, w on its lower bound) is where failed runs end.
//   starts         "halton": a Halton sequence with a seeded rotation (Cranley-Patterson), so the
//                  starts of one run fill the box and two seeds give different runs; "uniform": plain
//                  seeded uniform points.
// The first attempt starts from the run's start (--start, or the seeded uniform point every method
// that takes a start gets), the later ones from the sequence. It evaluates only through the
// Objective (its inner methods' Run).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "optimizers/optimizer.h"

namespace pendubench {

struct PortfolioOptions {
  std::string methods = "nlopt.ld_slsqp.eq,ipopt.multiple_shooting";  // cycled, comma-separated
  long attempt_cost = 3000;                                           // cost cap of one local solve
  double amplitude_floor = 0.2;   // |A_i| >= floor * bound at the starts; 0: anywhere in the box
  std::string starts = "halton";  // halton | uniform

  static const OptionFields<PortfolioOptions>& Fields();
  void Validate() const;  // throws OptionError naming the option
};

class Portfolio : public Optimizer {
 public:
  explicit Portfolio(PortfolioOptions options);
  // Needs a cost budget or a wall budget (nothing else ends it) and one method that takes the
  // problem; the methods that do not (e.g. multiple shooting without segments) are skipped.
  void CheckSetup(const Problem& problem, const Budget& budget) const override;
  bool takes_start() const override { return true; }
  long MaxBatchCost(int dimension) const override;

  // The k-th start of the sequence (k = 0, 1, ...) of a run with this seed: public for the tests.
  std::vector<double> Start(const Problem& problem, uint64_t seed, long k) const;

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override;
  // The methods (indices into methods_) whose set-up check accepts the problem and budget.
  std::vector<size_t> Usable(const Problem& problem, const Budget& budget) const;
  PortfolioOptions options_;
  std::vector<std::string> names_;
  std::vector<std::unique_ptr<Optimizer>> methods_;
};

}  // namespace pendubench
