// Ipopt 3.11.9 on a Hermite-Simpson transcription (core/collocation.h): the defects as equalities
// with their sparse Jet Jacobian, the boundary states and |u| <= umax as variable bounds, the
// Lagrangian's Hessian from HermiteSimpson::LagrangianHessian (or Ipopt's limited-memory one), the
// same application settings as optimizers/ipopt_adapter.cc.
//
// Not an Optimizer of the registry: its variables are the trajectory, not a controller's theta, so
// no Objective counts rollouts; the cost is Ipopt's iterations and the wall time, reported here.
// Threads: MUMPS is not thread-safe; this solver takes its own process-wide lock, which does not
// exclude a concurrent ipopt.shooting run (no caller does both at once).
#pragma once

#include <string>
#include <vector>

#include "core/collocation.h"

namespace pendubench {

struct CollocationSolverOptions {
  double tol = 1e-10;              // Ipopt's overall (scaled NLP error) tolerance
  double constr_viol_tol = 1e-10;  // max |defect| at convergence
  int max_iter = 3000;             // Ipopt iteration limit
  int print_level = 0;             // Ipopt's console output level (0: silent)
  // "differenced": the Lagrangian's Hessian by central differences of exact Jet gradients (Newton
  // steps: tens of iterations, but from a poor guess it can land on a spurious high-effort optimum
  // of the discretisation); "limited-memory": Ipopt's L-BFGS (hundreds of iterations, and it can
  // stall short of tol = 1e-10); "staged": L-BFGS to staged_tol, then differenced to tol.
  std::string hessian = "staged";
  double staged_tol = 1e-6;
  int limited_memory_max_history = 20;  // L-BFGS pairs, with hessian = limited-memory

  void Validate() const;  // throws std::invalid_argument naming the option
};

struct CollocationSolution {
  bool converged = false;  // Ipopt reported Solve_Succeeded or Solved_To_Acceptable_Level
  std::string status;      // Ipopt's return status by name
  int iterations = 0;
  double objective = 0;   // at z
  double max_defect = 0;  // max |defect| at z
  double wall_s = 0;
  std::vector<double> z;  // the final iterate (the guess if Ipopt returned none)
};

// Solves from the guess (clamped into the bounds). Never throws for a solver failure: the status
// says what happened.
CollocationSolution SolveCollocation(const HermiteSimpson& transcription, const std::vector<double>& guess,
                                     const CollocationSolverOptions& options);

}  // namespace pendubench
