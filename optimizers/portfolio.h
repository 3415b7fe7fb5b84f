// "portfolio": the default for a researcher who wants a steering torque, and a strong baseline for
// every comparison. It spends the budget on what the comparison shows works: short local solves of
// the equality-constrained formulations (the terminal conditions of eq. 8 as constraints), each from a
// new start of a seeded space-filling sequence, cycling through a list of methods, until the eps0
// target (a verified success is decided by the run contract as for every method) or the budget.
//
// The choices, each an option:
//   methods        the local methods cycled through (among those that take part on the arm). The
//                  default, on the Pendubot (2 joints): four attempts of NLopt's SLSQP on the terminal
//                  constraints (200 per parameter each), two of Ceres' Levenberg-Marquardt on multiple
//                  shooting (6 segments, 100 per parameter each, stopping once an iteration lowers
//                  |g|^2 by less than 1%: dense solves of a few milliseconds, no interior-point fixed
//                  cost), then one of Ipopt on multiple shooting, which succeeds from starts where the
//                  cheaper two do not but costs tens of milliseconds an attempt. On chains (3 joints
//                  and more) Ipopt alone, chosen on random chains (results/arms/cycle*: 40 chains of
//                  3 to 6 links of a tuning seed, one change per variant): it solved 34 of 40, with
//                  SLSQP beside it 18, with Ceres' LM 29; an attempt cost of 200 or 750 solved 30,
//                  a screen of 32 or 512 candidates 31 and 32, 3 or 4 segments per joint 33 (at
//                  under half the 90th-percentile cost of a solved run, but 5-8% more in median on the
//                  Pendubot's cases and random targets in scratch runs of portfolio.toml and
//                  portfolio_targets.toml, so 2 stays). results/performance/time_to_solution
//                  measures the methods alone and together; at a budget of 5000 rollouts it solves
//                  35 of 40 runs, Ipopt alone 32 (results/sensitivity/budget5000). These
//                  per-method settings come with the default list; a `methods` of one's own starts
//                  without them.
//   attempt_cost   the cost one attempt may spend (Objective::set_phase_cost_limit) per free parameter
//                  (375: 6000 on a three-link arm's 16): a solve that has not converged by then is
//                  rarely converging to a solution; the next start is cheaper. Per parameter because
//                  a Jacobian costs n + 1 rollouts, so a chain's solve needs more cost per iteration.
//                  METHOD.attempt_cost overrides it for one method.
//   segments       the shooting segments of the multiple-shooting methods per joint (2: 6 on a
//                  three-link arm, 8 on a four-link one; METHOD.segments overrides it): a chain's
//                  terminal state is far more sensitive to theta than the Pendubot's, and shorter
//                  segments keep each one's sensitivity, and the basin of a local solve, moderate.
//   METHOD.joints  the arms a method takes part on, by their joints: "2", "-2" (at most 2), "3-" (at
//                  least 3) or "2-4"; every arm if absent (and every problem that is not an arm).
//   METHOD.turns   the attempts a method takes in a row each cycle (1).
//   screen         the candidates of one attempt (128): the next `screen` points of the start sequence
//                  are rolled out as one batch (Objective::ConstraintsBatch, SIMD lanes) and the
//                  attempt starts from the one of least |c|^2, the terminal conditions at equal weight
//                  (the fitness weighs the angles' errors by beta, 1e-3 on the paper's cases, and
//                  would favour starts that end still but far from the target); 1: no screening.
//                  Measured with the rest of the default on random-target runs (scratch suites: the
//                  committed seeds and two more): 32 candidates screened by the fitness gave a 90th
//                  percentile of 8 000 fitness evaluations of wall time (400 runs), 32 by |c|^2 point
//                  by point 4 800, 128 by |c|^2 in a batch 2 900 (600 runs each; 256: 2 700, with 595
//                  successes of 600 against 599).
//   frequency      "period" (the default): starts uniform in the period 2 pi / w, which samples the
//                  slow motions that far targets need (w near its lower bound: the random targets'
//                  solutions lie at w 2 to 3.5 of [2, 10]) as often as the fast ones; "w": uniform in
//                  w. With the rest of the default, "w" solved 590 of 600 random-target runs against
//                  599, at a 90th percentile of 7 300 fitness evaluations against 2 900; on the chains
//                  of results/nlink the two solved 238 of 240 each.
//   amplitude_floor  starts keep every amplitude (parameters named A...) at least this fraction of its
//                  bound away from zero, with a seeded sign: the low-energy basin of the fitness (all
//                  amplitudes near zero, w on its lower bound) is where failed runs end.
//   METHOD.KEY     an option of one of the methods, e.g. ipopt.multiple_shooting.segments = 8.
//   starts         "halton": a Halton sequence with a seeded rotation (Cranley-Patterson), so the
//                  starts of one run fill the box and two seeds give different runs; "uniform": plain
//                  seeded uniform points.
// The run's start (--start, or the seeded uniform point every method that takes a start gets) is the
// first attempt's first candidate, the sequence's points the others. It evaluates only through the
// Objective (its inner methods' Run).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "optimizers/optimizer.h"

namespace pendubench {

struct PortfolioOptions {
  std::string methods = "nlopt.ld_slsqp.eq,ceres.lm.multiple_shooting,ipopt.multiple_shooting";  // cycled
  double attempt_cost = 375;         // cost cap of one local solve, per free parameter
  double segments = 2;               // multiple-shooting segments per joint (rounded, >= 1)
  double amplitude_floor = 0.2;      // |A_i| >= floor * bound at the starts; 0: anywhere in the box
  std::string starts = "halton";     // halton | uniform
  std::string frequency = "period";  // w | period: starts uniform in w or in the period 2 pi / w
  int screen = 128;                  // candidates per attempt: it starts from the one of least |c|^2

  // The METHOD.KEY settings that come with the default `methods` (see above).
  static const OptionMap& DefaultMethodSettings();
  static const OptionFields<PortfolioOptions>& Fields();
  void Validate() const;  // throws OptionError naming the option
};

class Portfolio : public Optimizer {
 public:
  // method_options: the METHOD.KEY=VALUE entries, METHOD one of options.methods (the longest name
  // that prefixes a key takes it, so nlopt.ld_slsqp.eq.KEY is not nlopt.ld_slsqp's); KEY joints and
  // attempt_cost are the portfolio's, every other KEY the method's own option.
  explicit Portfolio(PortfolioOptions options, OptionMap method_options = {});
  // Needs a cost budget or a wall budget (nothing else ends it) and one method that takes the
  // problem; the methods that do not (e.g. multiple shooting without segments) are skipped.
  void CheckSetup(const Problem& problem, const Budget& budget) const override;
  bool takes_start() const override { return true; }
  bool polishes() const override { return true; }  // the reference polish is on by default
  long MaxBatchCost(int dimension) const override;

  // The k-th start of the sequence (k = 0, 1, ...) of a run with this seed: public for the tests.
  std::vector<double> Start(const Problem& problem, uint64_t seed, long k) const;
  // The start of attempt k (0, 1, ...): the candidate of least fitness among its `screen`, evaluated
  // through the objective as one batch; candidate 0 is the run's start, candidate j > 0 the sequence's
  // point j - 1, attempt k screens [k screen, (k + 1) screen) (its first candidates alone where the
  // budget has less left than screen). Public for the tests.
  std::vector<double> AttemptStart(Objective& objective, const RunContext& run, long attempt) const;
  // The shooting segments the multiple-shooting methods get on an arm of this many joints.
  int SegmentsFor(int joints) const;

 private:
  // The methods (all of options.methods) as they run on an arm of this many joints; null for a method
  // that does not take part on it (METHOD.joints).
  std::vector<std::unique_ptr<Optimizer>> MethodsFor(int joints) const;
  SearchOutcome Search(Objective& objective, const RunContext& run) const override;
  // The methods (indices into methods_) whose set-up check accepts the problem and budget.
  std::vector<size_t> Usable(const std::vector<std::unique_ptr<Optimizer>>& methods, const Problem& problem,
                             const Budget& budget) const;
  PortfolioOptions options_;
  std::vector<std::string> names_;
  std::vector<OptionMap> method_options_;  // each method's own METHOD.KEY entries
  struct Plan {
    int least, most;      // the arms it takes part on, in joints
    int turns;            // attempts in a row per cycle
    double attempt_cost;  // cost cap per free parameter
  };
  std::vector<Plan> plans_;                          // each method's METHOD.joints, .turns, .attempt_cost
  std::vector<std::unique_ptr<Optimizer>> methods_;  // as constructed from them (MaxBatchCost)
};

}  // namespace pendubench
