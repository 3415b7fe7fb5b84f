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

#include "core/fitness_function.h"
#include "core/parallel.h"
#include "core/problem.h"

namespace pendubench {

struct Budget {
  long max_cost = 0;          // rollouts + (n + 1) * derivative rollouts; 0: unlimited
  double max_wall_s = 0;      // 0: unlimited
  double target_ft = 0;       // stop once the best ft (fast integrator) is <= this; 0: never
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
  // pool may be null (serial). The function and pool must outlive the Objective. Any
  // FitnessFunction works; a SteeringProblem is recognised, and only then is problem() available.
  Objective(const FitnessFunction& function, Budget budget, ThreadPool* pool = nullptr);

  // The Pendubot problem being minimised; throws std::logic_error when the function is not a
  // SteeringProblem (an analytic test function): check steering_problem() first in generic code.
  const SteeringProblem& problem() const;
  const SteeringProblem* steering_problem() const { return steering_; }
  const FitnessFunction& function() const { return function_; }
  int dimension() const { return function_.num_parameters(); }
  Bounds bounds() const { return function_.bounds(); }
  int num_residuals() const { return function_.num_residuals(); }
  int num_constraints() const { return function_.num_constraints(); }
  const Budget& budget() const { return budget_; }
  ThreadPool* pool() const { return pool_; }

  // ft of one point; one rollout. Not thread-safe: use EvaluateBatch for populations.
  double Evaluate(std::span<const double> theta);
  // ft of each point, in parallel over the pool. Counts, best point and trace are updated in index
  // order afterwards, so the result does not depend on the thread count.
  void EvaluateBatch(std::span<const std::vector<double>> thetas, std::span<double> ft);
  // Residuals (one rollout) and residuals with Jacobian (one derivative rollout); both update the
  // best point with |r|^2.
  bool Residuals(std::span<const double> theta, std::span<double> r);
  bool Jacobian(std::span<const double> theta, std::span<double> r, std::span<double> jacobian);
  // Equality constraints (for the Pendubot: the terminal conditions of eq. 8) and their Jacobian;
  // also update the best point with ft (FitnessFunction::FitnessAtConstraints).
  bool Constraints(std::span<const double> theta, std::span<double> c);
  bool ConstraintJacobian(std::span<const double> theta, std::span<double> c, std::span<double> jacobian);

  // True once the budget is spent or the target reached; optimizers poll this and stop.
  bool Stop() const { return stop_reason() != StopReason::kNone; }
  StopReason stop_reason() const;
  // Remaining cost (LONG_MAX when unlimited).
  long remaining_cost() const;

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

 private:
  void Record(std::span<const double> theta, double ft);

  const FitnessFunction& function_;
  const SteeringProblem* steering_;  // function_ when it is the Pendubot problem, else null
  Budget budget_;
  ThreadPool* pool_;
  long derivative_weight_;
  long rollouts_ = 0, derivative_rollouts_ = 0;
  double best_ft_ = FitnessFunction::kFailureFitness;
  std::vector<double> best_theta_;
  std::vector<TracePoint> trace_;
  std::chrono::steady_clock::time_point start_;
  double cpu_start_s_;
};

}  // namespace pendubench
