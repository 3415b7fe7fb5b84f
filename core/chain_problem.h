// The steering problem of a planar chain of n links (n = 2..kMaxLinks) with any passive joints,
// computed for one n at compile time: what SteeringProblem forwards every method to. The paper's
// Pendubot is n = 2 with joint 2 passive (ChainModel<2> takes the paper's closed forms there).
// theta -> x(tf) by ChainRolloutSteps -> ft = E(tf) + sum_j beta_j (q_j(tf) - q_jd)^2 (eq. 19), the
// residual r with |r|^2 = ft, the terminal equalities (q(tf) - qd, q'(tf)), their Jacobians by Jets,
// the fast integrator's check and the CVODES reference.
//
// The terminal equalities are dependent in one row, whichever joints are passive. The angular
// momentum about joint 1, L = sum_k M_1k q_k', obeys dL/dt = tau_1: with joint 1 active its torque
// is a full period of zero-mean harmonics, so L(tf) = L(0) (eqs. 11-15); with joint 1 passive L is
// constant along the whole motion (a first-order nonholonomic constraint). Either way L(tf) = L(0)
// for every theta, so once q'(tf) = 0 on n - 1 joints the last follows: the 2n rows have rank at
// most 2n - 1 (tests/core/problem_test.cc checks it).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "core/batch.h"
#include "core/case.h"
#include "core/problem_interface.h"
#include "core/reference.h"

namespace pendubench {

// Also the chain's multiple-shooting segments (state (q_1..q_n, q_1'..q_n')).
class ChainSteering : public ShootingSegments {
 public:
  virtual int links() const = 0;
  int num_residuals() const { return 2 * links(); }    // sqrt(beta_j) (q_j - q_jd), then E's roots
  int num_constraints() const { return 2 * links(); }  // q(tf) - qd, q'(tf)
  // All 2 n rows, less q1'(tf) (row n) when the start has no angular momentum about joint 1: then
  // L(tf) = 0 for every theta, and q_j'(tf) = 0 for j >= 2 with L(tf) = M_11 q1'(tf) = 0 gives
  // q1'(tf) = 0 because M_11 > 0.
  virtual std::vector<int> independent_constraints() const = 0;

  virtual double Fitness(std::span<const double> theta) const = 0;
  // ft of each point, SIMD lanes at a time on path (kScalar: Fitness point by point); each equal to
  // Fitness to the bit.
  virtual void FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft, SimdPath path) const = 0;
  // c (2n per point) and ft of each point the same way; each equal to Constraints' to the bit.
  virtual void ConstraintsBatch(std::span<const std::vector<double>> thetas, std::span<double> c, std::span<double> ft,
                                SimdPath path) const = 0;
  virtual bool Residuals(std::span<const double> theta, std::span<double> r) const = 0;
  virtual bool Jacobian(std::span<const double> theta, std::span<double> r, std::span<double> jacobian) const = 0;
  virtual bool Constraints(std::span<const double> theta, std::span<double> c, double* fitness) const = 0;
  virtual bool ConstraintJacobian(std::span<const double> theta, std::span<double> c, std::span<double> jacobian,
                                  double* fitness) const = 0;
  // x(tf) = (q, q') by the fast integrator (2n values). False on failure.
  virtual bool Terminal(std::span<const double> theta, std::span<double> x) const = 0;
  // The largest difference between x(tf) at the grid's steps and at twice as many; infinity on failure.
  virtual double FastError(std::span<const double> theta) const = 0;
  virtual TerminalReport Evaluate(std::span<const double> theta) const = 0;
  virtual TerminalReport Verify(std::span<const double> theta, const ReferenceOptions& options) const = 0;
  // The energy and the angular momentum about joint 1 of a state (q, q').
  virtual double KineticEnergy(std::span<const double> x) const = 0;
  virtual double AngularMomentum(std::span<const double> x) const = 0;
  // Sampled: by the fast integrator at every step over [0, tf], or by CVODES every sample_dt over
  // [0, max(horizon_s, tf)].
  virtual std::vector<Sample> Trajectory(std::span<const double> theta, bool reference, double horizon_s,
                                         double sample_dt, const ReferenceOptions& options) const = 0;
};

// For any case (2..kMaxLinks links). The case's layout must have one series per active joint.
// tangent_path is where the Jacobians and the segments' derivatives run: SIMD tangent lanes or
// (kScalar) ceres::Jets, the same bits either way. Throws std::invalid_argument if the layout does
// not fit or this CPU cannot run the path.
std::unique_ptr<const ChainSteering> MakeChainSteering(const Case& c, SimdPath tangent_path = BestSimdPath());

}  // namespace pendubench
