// Problem: what an Objective evaluates. SteeringProblem (core/problem.h) is the one real
// implementation; tests implement it for smooth functions with known minima (a shifted sphere,
// Rosenbrock) so every optimizer can be checked on them through the same door.
#pragma once

#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/fourier.h"
#include "core/model.h"

namespace pendubench {

// The terminal report of one point: the paper's goal (eq. 8) and fitness (eq. 19), per joint.
// Problems without an arm behind them fill ft, ok and message only.
struct TerminalReport {
  bool ok = false;
  std::string message;     // failure reason; empty when ok
  std::string integrator;  // the fast scheme ("dop853", "rk4"), "cvodes", or the test problem's name
  // Per joint (n entries for an n-link arm, 2 for the Pendubot; empty for test problems): q(tf),
  // q'(tf), q(tf) - qd, rad and rad/s.
  std::vector<double> q, dq, err_q;
  double energy = 0;  // E(tf), J
  double ft = 0;      // eq. 19
  // ft by the verification's check figure (Runge-Kutta-Fehlberg 7(8), same tolerances; see
  // VerificationPair) where Verify has one; NaN elsewhere (the fast integrator, test problems). Two figures that
  // straddle eps0 make a run marginal.
  double ft_check = std::numeric_limits<double>::quiet_NaN();
  double tf_s = 0;
  double peak_torque_nm = 0;  // max |u(t)| over [0, tf), the largest over the active joints
  double effort = 0;          // integral of u^2 over [0, tf], N^2 m^2 s (summed over active joints)
  // Largest angle error and speed at tf over the joints: the paper asks for 1e-4 rad and 1e-5 rad/s.
  double max_angle_error() const;
  double max_speed() const;
};

// The one success rule, for every judge (the run contract, the Objective's confirmed target stop,
// reports, simulate, optimal): a report meets a threshold when it is ok and its ft is at or below
// it, and so is its check figure where it has one (ft_check not NaN). The two figures straddling
// the threshold make it marginal: counted apart, never a success.
enum class Verdict { kSuccess, kMarginal, kFailure };
Verdict Judge(const TerminalReport& report, double threshold);
// The same from the two figures alone (a run record's verified_ft and verified_ft_check; NaN
// check: none).
Verdict Judge(double ft, double ft_check, double threshold);
const char* ToString(Verdict v);  // "success", "marginal", "failure"

// A capability: multiple shooting. The problem's state (state_size numbers) integrated by the fast
// integrator over a range of its steps; chaining the ranges [0, steps) from initial_state() gives
// the single-shooting terminal state. Optimizers reach it only through Objective::Segments.
class ShootingSegments {
 public:
  virtual ~ShootingSegments() = default;
  virtual int state_size() const = 0;
  virtual int steps() const = 0;
  virtual std::vector<double> initial_state() const = 0;
  virtual std::vector<double> target_state() const = 0;
  // The components of x(tf) - target_state() that are independent equalities (see
  // Problem::independent_constraints).
  virtual std::vector<int> terminal_rows() const = 0;
  // end = the state after steps [step_begin, step_end) from start; with a non-empty jacobian also
  // d end / d(theta, start), row-major state_size x (n + state_size), theta's columns first. False on
  // failure; throws std::invalid_argument on a bad range or size.
  virtual bool Segment(std::span<const double> theta, std::span<const double> start, int step_begin, int step_end,
                       std::span<double> end, std::span<double> jacobian) const = 0;
};

class Problem {
 public:
  // Returned by Fitness when an evaluation fails (non-finite input or state); also an upper clamp.
  static constexpr double kFailureFitness = 1e30;

  virtual ~Problem() = default;
  virtual int num_parameters() const = 0;
  virtual Bounds bounds() const = 0;
  virtual int num_residuals() const = 0;
  virtual int num_constraints() const = 0;
  // Success threshold on the verified fitness.
  virtual double eps0() const = 0;

  // The fitness; kFailureFitness on failure. Every method is const and thread-safe.
  virtual double Fitness(std::span<const double> theta) const = 0;
  // r with |r|^2 = Fitness. False on failure.
  virtual bool Residuals(std::span<const double> theta, std::span<double> r) const = 0;
  // r and dr/dtheta, row-major num_residuals x n.
  virtual bool Jacobian(std::span<const double> theta, std::span<double> r, std::span<double> jacobian) const = 0;
  // Equality constraints c(theta) = 0 at a solution, and the fitness at the same point (both from
  // one evaluation). False on failure.
  virtual bool Constraints(std::span<const double> theta, std::span<double> c, double* fitness) const = 0;
  // c and dc/dtheta, row-major num_constraints x n, and the fitness at theta.
  virtual bool ConstraintJacobian(std::span<const double> theta, std::span<double> c, std::span<double> jacobian,
                                  double* fitness) const = 0;
  // The independent check of a point that decides success (the reference integrator for the
  // Pendubot).
  virtual TerminalReport Verify(std::span<const double> theta) const = 0;
  // The same report from the fast evaluation.
  virtual TerminalReport Evaluate(std::span<const double> theta) const = 0;

  // Names of the free parameters, for messages and tables; default x1..xn.
  virtual std::vector<std::string> parameter_names() const;
  // The rows of Constraints that are independent for every theta (a structural fact of the
  // problem, not a numerical rank at one point); default all.
  virtual std::vector<int> independent_constraints() const;
  // Per free parameter, the period of the fitness in it (2 pi for a Fourier phase), 0 where it has
  // none; default none. A method may let a parameter whose box spans a whole period move freely and
  // evaluate it wrapped into the box: the same point, and no bound to stall on.
  virtual std::vector<double> periods() const;

  // A rollout's cost in base rollouts (core/fidelity.h): the fast integrator's steps over the base
  // steps, rounded up. The Objective charges every evaluation this many times; default 1.
  virtual int rollout_weight() const { return 1; }
  // The same problem at a finer fidelity of its fast model (twice the steps), or null where there
  // is none (the default; an explicit step count; the finest rung). The Objective moves to it when
  // a target check finds the fast and reference terminal states apart.
  virtual std::unique_ptr<const Problem> Refined() const { return nullptr; }

  // Capabilities beyond the above; each absent unless a problem overrides it.
  // Multiple-shooting segments, or null.
  virtual const ShootingSegments* segments() const { return nullptr; }
  // Closed forms of secondary objectives with their gradients in theta (no rollout): the control
  // effort (integral of u^2 over the motion) and the duration tf. has_* false: absent (the
  // functions then throw std::logic_error); duration_is_free: tf depends on theta.
  virtual bool has_effort_and_duration() const { return false; }
  virtual bool duration_is_free() const { return false; }
  virtual double Effort(std::span<const double> theta, std::span<double> gradient) const;
  virtual double Duration(std::span<const double> theta, std::span<double> gradient) const;
  // Batched fitness: ft[i] = Fitness(thetas[i]), the same numbers, computed batch_lanes() points
  // at a time (SIMD lanes) where the problem can. Default: one lane, Fitness point by point.
  virtual int batch_lanes() const { return 1; }
  virtual void FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft) const;
  // Batched constraints: c(thetas[i]) in c[i m, (i + 1) m) (m = num_constraints()) and its fitness in
  // ft[i], the numbers Constraints gives (NaN constraints and kFailureFitness where it fails), in SIMD
  // lanes where the problem can. Default: Constraints point by point.
  virtual void ConstraintsBatch(std::span<const std::vector<double>> thetas, std::span<double> c,
                                std::span<double> ft) const;
};

}  // namespace pendubench
