// The free-control optimum of a case: the torque of each active joint any function of time,
// transcribed by Hermite-Simpson collocation (core/collocation.h) and solved by Ipopt
// (optimizers/collocation_ipopt.h). One strategy for `pendubench optimal`, Python and any caller:
//   guess      a Fourier solution's trajectory (warm start), else the straight line, first solved on
//              a coarse mesh when the requested one is fine;
//   solve      at N intervals, then at 2N from the N solution's interpolants as the mesh check;
//   verify     the interpolated torques re-simulated by CVODES (BDF and the Adams check), judged by
//              the one verdict (core/problem_interface.h: Judge);
//   refine     while the N solution's torques miss eps0 (the scheme's O(h^4) error, not Ipopt's),
//              the 2N solution is checked in its place, up to max_intervals.
// Any arm: the Pendubot and the n-link chains go through one chain transcription.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/case.h"
#include "core/collocation.h"
#include "optimizers/collocation_ipopt.h"

namespace pendubench {

struct FreeControlRequest {
  CollocationObjective objective = CollocationObjective::kEffort;
  // Effort and feasible: the fixed final time (0: a warm start's own period, else an error).
  // Time: the initial guess (0: the warm start's period, else 2 s).
  double tf_s = 0;
  double umax_nm = 0;  // |u_j| <= umax; > 0 required for the time objective
  int intervals = 100;
  int max_intervals = 1600;  // mesh refinement up to this many intervals (intervals: none)
  // A Fourier solution of the case (its free parameters) to start from, and a name for it in the
  // report (a solution file's path); none: the straight line.
  std::optional<std::vector<double>> fourier_theta;
  std::string fourier_name = "fourier";
  // Ipopt's Hessian: "auto" (differenced from a Fourier start and for the 2N check, staged from the
  // straight line), "staged", "differenced", "limited-memory".
  std::string hessian = "auto";
  bool print = false;  // Ipopt's iteration log

  void Validate() const;  // throws std::invalid_argument naming the field
};

struct FreeControlResult {
  HermiteSimpson transcription;  // the mesh whose solution is reported (after refinement)
  CollocationSolution solution;
  HermiteSimpson mesh_transcription;  // its 2N mesh check
  CollocationSolution mesh;
  std::vector<int> intervals_tried;
  double mesh_difference = 0;  // |mesh objective - objective| / |objective|
  bool mesh_agrees = false;    // both converged and (feasibility, or within kMeshTolerance)
  CollocationCheck check;      // CVODES re-simulation of the interpolated torques
  bool success = false, marginal = false;
  std::string hessian_used, guess;
  std::vector<std::string> control_names;  // tauJ_nm per active joint
  double wall_s = 0;

  static constexpr double kMeshTolerance = 0.01;  // N and 2N optima must agree to 1%

  // One column per control (the quadratic interpolation's knots and midpoints).
  std::string ControlsCsv() const;
  // The report: case, mesh, Ipopt, the mesh check, the verified figures, success and marginal.
  nlohmann::json Json(const Case& c, const FreeControlRequest& request) const;
};

// Throws std::invalid_argument for a request the objective cannot take (no tf for effort, no umax
// for time) or a warm start of the wrong size; never for a solver failure (the result says).
FreeControlResult SolveFreeControl(const Case& c, const FreeControlRequest& request);

}  // namespace pendubench
