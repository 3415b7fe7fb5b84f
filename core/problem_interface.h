// Problem: what an Objective evaluates. SteeringProblem (core/problem.h) is the one real
// implementation; tests implement it for smooth functions with known minima (a shifted sphere,
// Rosenbrock) so every optimizer can be checked on them through the same door.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/fourier.h"
#include "core/model.h"

namespace pendubench {

// The terminal report of one point: the paper's goal (eq. 8) and fitness (eq. 19). Problems
// without a Pendubot behind them fill ft, ok and message only.
struct TerminalReport {
  bool ok = false;
  std::string message;     // failure reason; empty when ok
  std::string integrator;  // the fast scheme ("dop853", "rk4"), "cvodes", or the test problem's name
  State<double> x;         // state at tf
  double energy = 0;       // E(tf), J
  double ft = 0;           // eq. 19
  double err_q1 = 0, err_q2 = 0;  // q(tf) - qd, rad
  double tf_s = 0;
  double peak_torque_nm = 0;  // max |u(t)| over [0, tf)
  double effort = 0;          // integral of u^2 over [0, tf], N^2 m^2 s (summed over active joints)
  // Per joint (n entries for an n-link chain, 2 for the Pendubot; empty for test problems):
  // q(tf), q'(tf), q(tf) - qd. x, err_q1 and err_q2 above carry joints 1 and 2.
  std::vector<double> q, dq, err_q;
  // Largest angle error and speed at tf: the paper asks for 1e-4 rad and 1e-5 rad/s.
  double max_angle_error() const;
  double max_speed() const;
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
};

}  // namespace pendubench
