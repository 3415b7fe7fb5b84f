// FitnessFunction: what an Objective evaluates. A box-bounded function ft(theta) >= 0 to minimise,
// with an optional least-squares form (r with |r|^2 = ft, and its Jacobian) and optional equality
// constraints c(theta) = 0. SteeringProblem is the one implementation for the Pendubot; tests and
// conformance suites implement it for analytic functions (sphere, Rosenbrock) so every optimizer
// can be checked on a smooth problem through the same counted door.
//
// Every method is const and must be thread-safe (the Objective evaluates populations in parallel).
#pragma once

#include <span>

#include "core/fourier.h"  // Bounds

namespace pendubench {

class FitnessFunction {
 public:
  // Returned by Fitness when a point cannot be evaluated; also an upper clamp.
  static constexpr double kFailureFitness = 1e30;

  virtual ~FitnessFunction() = default;

  virtual int num_parameters() const = 0;
  virtual Bounds bounds() const = 0;
  // ft(theta) >= 0; kFailureFitness on failure.
  virtual double Fitness(std::span<const double> theta) const = 0;

  // Least-squares form; num_residuals() == 0: not provided (Residuals and Jacobian return false).
  virtual int num_residuals() const { return 0; }
  // r with |r|^2 = ft. False on failure.
  virtual bool Residuals(std::span<const double> theta, std::span<double> r) const { return false; }
  // r and dr/dtheta, row-major num_residuals() x n. False on failure.
  virtual bool Jacobian(std::span<const double> theta, std::span<double> r, std::span<double> jacobian) const {
    return false;
  }

  // Equality constraints c(theta) = 0; num_constraints() == 0: none (both calls return false).
  virtual int num_constraints() const { return 0; }
  virtual bool Constraints(std::span<const double> theta, std::span<double> c) const { return false; }
  // c and dc/dtheta, row-major num_constraints() x n.
  virtual bool ConstraintJacobian(std::span<const double> theta, std::span<double> c,
                                  std::span<double> jacobian) const {
    return false;
  }
  // ft at a point whose constraints c were just computed, so the Objective can track the best point
  // of a constrained method. Override when ft follows from c without another evaluation; the
  // default evaluates Fitness again (not counted: meant for cheap analytic functions).
  virtual double FitnessAtConstraints(std::span<const double> theta, std::span<const double> c) const {
    return Fitness(theta);
  }
};

}  // namespace pendubench
