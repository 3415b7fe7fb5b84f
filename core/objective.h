// Objective: one per optimization run, the only door an optimizer evaluates the problem through.
// It counts rollouts (values) and derivative rollouts (Jacobians) separately, enforces the budget,
// keeps the best point seen and an anytime trace of improvements.
//
// Cost model: a derivative rollout (one forward-mode pass giving r and dr/dtheta) is charged as
// n + 1 rollouts, what forward differences would cost, so gradient-based methods are not made to
// look free. The budget is on that combined cost.
#pragma once

#include <chrono>
#include <span>
#include <vector>

#include "core/parallel.h"
#include "core/problem_interface.h"

namespace pendubench {

struct Budget {
  long max_cost = 0;      // rollouts + (n + 1) * derivative rollouts; 0: unlimited
  double max_wall_s = 0;  // 0: unlimited
  double target_ft = 0;   // stop once the best ft (fast integrator) is <= this; 0: never
  // The target stop needs the reference's word: where the best ft first reaches target_ft the
  // Objective verifies that point (Problem::Verify, every figure <= target_ft) and stops only if it
  // holds; otherwise the search goes on and the fast figure must come a decade lower before the next
  // check (at most kMaxTargetChecks per run). Off: the fast figure alone stops the run.
  bool confirm_target = true;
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

  const Problem& problem() const { return problem_; }
  int dimension() const { return problem_.num_parameters(); }
  Bounds bounds() const { return problem_.bounds(); }
  const Budget& budget() const { return budget_; }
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
  // Remaining cost (LONG_MAX when unlimited), within the phase limit when one is set.
  long remaining_cost() const;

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
    return problem_.Effort(theta, gradient);
  }
  double Duration(std::span<const double> theta, std::span<double> gradient) const {
    return problem_.Duration(theta, gradient);
  }

  long rollouts() const { return rollouts_; }
  long derivative_rollouts() const { return derivative_rollouts_; }
  long cost() const { return rollouts_ + derivative_weight_ * derivative_rollouts_; }
  long derivative_weight() const { return derivative_weight_; }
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

  const Problem& problem_;
  Budget budget_;
  ThreadPool* pool_;
  long derivative_weight_;
  long rollouts_ = 0, derivative_rollouts_ = 0;
  long phase_cost_limit_ = 0;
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
