// Objective: one per optimization run, the only door an optimizer evaluates the problem through.
// It counts rollouts (values) and derivative rollouts (Jacobians) separately, enforces the budget,
// keeps the best point seen and an anytime trace of improvements.
//
// Cost model: a derivative rollout (one forward-mode pass giving r and dr/dtheta) is charged as
// n + 1 rollouts, what forward differences would cost, so gradient-based methods are not made to
// look free. Cost is in base rollouts (core/fidelity.h): a rollout of a problem whose fast
// integrator takes k times the base steps counts Problem::rollout_weight() = k of them, so a budget
// buys the same work at every fidelity. The budget is on that combined cost.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "core/parallel.h"
#include "core/problem_interface.h"

namespace pendubench {

struct PolishOutcome;  // core/polish.h

struct Budget {
  long max_cost = 0;      // rollouts + (n + 1) * derivative rollouts; 0: unlimited
  double max_wall_s = 0;  // 0: unlimited
  double target_ft = 0;   // stop once the best ft (fast integrator) is <= this; 0: never
  // The target stop needs the reference's word: where the best ft first reaches target_ft the
  // Objective verifies that point (Problem::Verify, every figure <= target_ft) and stops only if it
  // holds; otherwise the search goes on and the fast figure must come a decade lower before the next
  // check (at most kMaxTargetChecks per run). Off: the fast figure alone stops the run.
  bool confirm_target = true;
  // The reference polish (core/polish.h) of a point whose verification misses: at a rejected
  // target check and at the run's end. Unset: the optimizer's default (Optimizer::polishes,
  // on for `portfolio` only); Optimizer::Run resolves it before the search.
  std::optional<bool> polish = std::nullopt;
};

enum class StopReason { kNone, kTargetReached, kCostExhausted, kWallTimeExhausted };
const char* ToString(StopReason r);

struct TracePoint {
  long rollouts = 0;
  long derivative_rollouts = 0;
  long cost = 0;
  double wall_s = 0;
  double ft = 0;
};

class Objective {
 public:
  // pool may be null (serial). The problem and pool must outlive the Objective.
  Objective(const Problem& problem, Budget budget, ThreadPool* pool = nullptr);

  // The problem at its current fidelity: the one given, or its refinement after a false target
  // (Problem::Refined; every evaluation goes to it from then on).
  const Problem& problem() const { return *problem_; }
  int refinements() const { return static_cast<int>(refined_.size()); }
  // A target check whose fast and reference terminal states differ by more than this (rad, rad/s,
  // any joint) refines the problem: the fast model is too coarse at that point (core/fidelity.h).
  static constexpr double kRefineTolerance = 1e-7;
  // Fidelity checks: when the best ft first falls to kFidelityCheckFt (and then every three decades
  // lower, until the target), the best point's fast terminal state is compared with the reference's
  // (one rollout and one reference solve, charged), and the problem refined where they differ by more
  // than kRefineTolerance; at most kMaxFidelityChecks per run. Only with a confirmed target stop.
  static constexpr double kFidelityCheckFt = 1e-4;
  static constexpr int kMaxFidelityChecks = 6;
  int fidelity_checks() const { return fidelity_checks_; }
  // The largest difference between two reports' terminal states; 0 without states to compare.
  static double Disagreement(const TerminalReport& fast, const TerminalReport& reference);
  int dimension() const { return problem_->num_parameters(); }
  Bounds bounds() const { return problem_->bounds(); }
  const Budget& budget() const { return budget_; }
  // Whether the reference polish is on (Budget::polish, resolved; false when unset).
  bool polish() const { return budget_.polish.value_or(false); }
  void set_polish(bool on) { budget_.polish = on; }
  ThreadPool* pool() const { return pool_; }

  // ft of one point; one rollout. Not thread-safe: use EvaluateBatch for populations.
  double Evaluate(std::span<const double> theta);
  // ft of each point, SIMD lanes at a time (Problem::FitnessBatch) and in parallel over the pool.
  // Counts, best point and trace are updated in index order afterwards, so the result does not
  // depend on the thread count or the lane width.
  void EvaluateBatch(std::span<const std::vector<double>> thetas, std::span<double> ft);
  // Constraints of each point (num_constraints() per point in c) and their fitness, the same way
  // (Problem::ConstraintsBatch); one rollout per point.
  void ConstraintsBatch(std::span<const std::vector<double>> thetas, std::span<double> c, std::span<double> ft);
  // Residuals (one rollout) and residuals with Jacobian (one derivative rollout); both update the
  // best point with |r|^2.
  bool Residuals(std::span<const double> theta, std::span<double> r);
  bool Jacobian(std::span<const double> theta, std::span<double> r, std::span<double> jacobian);
  // Equality constraints (for the Pendubot the terminal conditions of eq. 8) and their Jacobian;
  // both update the best point with the fitness at theta.
  bool Constraints(std::span<const double> theta, std::span<double> c);
  bool ConstraintJacobian(std::span<const double> theta, std::span<double> c, std::span<double> jacobian);

  // True once the budget is spent or the target reached (and confirmed, Budget::confirm_target);
  // optimizers poll this and stop.
  bool Stop() const { return stop_reason() != StopReason::kNone; }
  StopReason stop_reason() const;
  // Remaining cost (LONG_MAX when unlimited), within the phase limit when one is set, in base
  // rollouts (the unit of cost()).
  long remaining_cost() const;
  // The same in the problem's rollouts: how many more fitness evaluations the budget allows.
  long remaining_rollouts() const;

  // A temporary cap on the cost, for meta-optimizers that run phases on one Objective (a global
  // phase of a hybrid gets a share of the budget): while set (> 0), Stop() is true and stop_reason()
  // is kCostExhausted once cost() >= limit, as if the budget were that small. 0 clears it.
  void set_phase_cost_limit(long limit) { phase_cost_limit_ = limit; }
  long phase_cost_limit() const { return phase_cost_limit_; }

  // Multiple shooting (the problem's ShootingSegments; throws std::logic_error if it has none): the
  // ends of the K segments [boundaries[k], boundaries[k + 1]) of the step grid, segment k starting
  // from starts[k] (K x state_size, row-major; starts[0] is normally the initial state). The
  // boundaries must run from 0 to steps(), so the segments together cover one period: charged as
  // one rollout; with jacobians (K x state_size x (n + state_size)) as one derivative rollout plus
  // state_size rollouts for the start-state directions. Records no point (a segment chain is not a
  // single-shooting evaluation). False if any segment fails.
  bool Segments(std::span<const double> theta, std::span<const double> starts, std::span<const int> boundaries,
                std::span<double> ends, std::span<double> jacobians);
  // The chain of the same segments from the initial state: ends[k] is the state at boundaries[k + 1]
  // of one single-shooting rollout (the multiple-shooting initial guess). One rollout; no point
  // recorded.
  bool ChainSegments(std::span<const double> theta, std::span<const int> boundaries, std::span<double> ends);
  // The problem's closed-form effort and duration (Problem::Effort, Duration): no rollout, not charged.
  double Effort(std::span<const double> theta, std::span<double> gradient) const {
    return problem_->Effort(theta, gradient);
  }
  double Duration(std::span<const double> theta, std::span<double> gradient) const {
    return problem_->Duration(theta, gradient);
  }

  // A reference solve the polish makes (one verification: the pair of reference integrators) is
  // charged this many base rollouts: Case A's verification takes about 54 fitness evaluations'
  // time (results/performance, BM_VerifyCaseA against BM_FitnessCaseA). The run contract's own
  // verification and the target checks stay uncharged.
  static constexpr long kReferenceSolveCost = 50;
  void ChargeReferenceSolve() { ++reference_solves_; }
  long reference_solves() const { return reference_solves_; }
  // Set while the polish runs: no target check starts inside it (it verifies its own points).
  bool polishing() const { return polishing_; }
  void set_polishing(bool on) { polishing_ = on; }
  // A point the polish turned into a verified success (at a target check or the run's end), with
  // its verification; null when none. The run contract reports it in place of the best fast point.
  const std::vector<double>* polished_theta() const { return polished_ ? &polished_theta_ : nullptr; }
  const TerminalReport& polished_report() const { return polished_report_; }
  // Adds a polish's steps and cost to the run's and keeps its point if it is a success (the target
  // check and the run contract's end call it).
  void RecordPolish(const PolishOutcome& p);
  int polish_steps() const { return polish_steps_; }
  long polish_cost() const { return polish_cost_; }

  long rollouts() const { return rollouts_; }
  long derivative_rollouts() const { return derivative_rollouts_; }
  // In base rollouts: each rollout and (n + 1) per derivative rollout, times the rollout weight of
  // the fidelity it ran at, plus the polish's reference solves times kReferenceSolveCost.
  long cost() const { return cost_ + kReferenceSolveCost * reference_solves_; }
  long derivative_weight() const { return derivative_weight_; }
  long rollout_weight() const { return rollout_weight_; }
  double wall_s() const;
  double cpu_s() const;  // process CPU time since construction (all threads)

  bool has_best() const { return !best_theta_.empty(); }
  double best_ft() const { return best_ft_; }
  const std::vector<double>& best_theta() const { return best_theta_; }
  // Improvements at least 10% below the previous trace point, plus the first; bounded by the
  // decades ft spans (at most kMaxTrace points), so memory stays flat however long the run.
  const std::vector<TracePoint>& trace() const { return trace_; }
  static constexpr size_t kMaxTrace = 1000;
  // Appends a final point at the current counts (call once when the run ends).
  void CloseTrace();

  // The target checks made so far (Budget::confirm_target) and how many the reference rejected.
  static constexpr int kMaxTargetChecks = 8;
  int target_checks() const { return target_checks_; }
  int rejected_targets() const { return target_checks_ - (target_confirmed_ ? 1 : 0); }
  // The reference's report of theta if a target check verified exactly this point, else null: the
  // run contract reuses it instead of verifying the same point twice.
  const TerminalReport* checked_report(std::span<const double> theta) const;

 private:
  void Record(std::span<const double> theta, double ft);
  void CheckTarget();
  void Charge(long rollouts, long derivative_rollouts);
  bool Refine();  // false when the problem has no finer fidelity
  void CheckFidelity();

  const Problem* problem_;
  std::vector<std::unique_ptr<const Problem>> refined_;
  std::vector<int> coarse_grids_;  // the segments' steps of the fidelities refined away
  Budget budget_;
  ThreadPool* pool_;
  long derivative_weight_;
  long rollout_weight_;
  long rollouts_ = 0, derivative_rollouts_ = 0, cost_ = 0;
  long phase_cost_limit_ = 0;
  long reference_solves_ = 0;
  double fidelity_check_ft_ = kFidelityCheckFt;
  int fidelity_checks_ = 0;
  bool polishing_ = false;
  bool polished_ = false;
  std::vector<double> polished_theta_;
  TerminalReport polished_report_;
  int polish_steps_ = 0;
  long polish_cost_ = 0;
  double best_ft_ = Problem::kFailureFitness;
  std::vector<double> best_theta_;
  std::vector<TracePoint> trace_;
  double stop_ft_;  // the best ft that triggers the next target check
  bool target_confirmed_ = false;
  int target_checks_ = 0;
  std::vector<double> checked_theta_;
  TerminalReport checked_report_;
  std::chrono::steady_clock::time_point start_;
  double cpu_start_s_;
};

}  // namespace pendubench
