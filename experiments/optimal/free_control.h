// The free-control optimum of a case: the torque of each active joint any function of time,
// transcribed by Hermite-Simpson collocation (core/collocation.h) and solved by Ipopt
// (optimizers/collocation_ipopt.h). One strategy for `pendubench optimal`, Python and any caller:
//   guess      a Fourier solution's trajectory (warm start), else the straight line, first solved on
//              a coarse mesh when the requested one is fine;
//   regularise the time objective's singular arcs (where its torque is not unique and the knots and
//              midpoints chatter): tf + w sum_j integral (u_j / umax)^2 dt, solved by continuation
//              w = 0.1, 0.05, 0.02, 0.01, ... towards time_regularisation, each from the last, kept
//              at the last weight whose torque does not zigzag (kMaxReversals); the unregularised
//              transcription is solved once from the result, to report how far its tf is (at most a
//              factor 1 + controls w above, CollocationSpec::effort_weight), and is reported in its
//              place where it does not zigzag (no singular arc: nothing to smooth);
//   solve      at N intervals, then at 2N from the N solution's interpolants as the mesh check;
//   verify     the interpolated torques re-simulated by CVODES (BDF and the Adams check), judged by
//              the one verdict (core/problem_interface.h: Judge);
//   polish     where a converged solution's torques miss eps0 (the scheme's O(h^4) error, not
//              Ipopt's), Gauss-Newton shooting on the reference's terminal residual with respect to
//              a smooth correction of the torque nodes (PolishChainCollocation), then verify again;
//   refine     while that still misses eps0, the 2N solution is checked (and polished) in its
//              place, up to max_intervals.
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
  // Time: the smallest weight of the effort regularisation the continuation may reach from
  // kRegularisationStart (0: none, the plain minimum time, whose singular arcs chatter).
  double time_regularisation = kDefaultTimeRegularisation;
  bool polish = true;  // shooting polish of a converged solution whose torques miss eps0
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

  static constexpr double kDefaultTimeRegularisation = 1e-3;
  static constexpr double kRegularisationStart = 0.1;
  // A torque zigzags when some control's node sequence turns more often than this with steps above
  // kReversalStep * umax (HermiteSimpson::NodeReversals); bang-bang arcs and smooth ones turn a few
  // times, a chattering arc at nearly every node.
  static constexpr int kMaxReversals = 8;
  static constexpr double kReversalStep = 0.01;
  static constexpr double kMaxTimeS = 1000;    // tf (and the time objective's guess) at most this
  static constexpr double kMaxTorqueNm = 1e6;  // umax at most this (no bound: leave it 0)

  void Validate() const;  // throws std::invalid_argument naming the field
};

// The time objective's regularisation as solved: the continuation's weights and the plain
// minimum time solved once from the regularised optimum.
struct TimeRegularisation {
  std::vector<double> weights;  // in the order solved
  double effort_weight = 0;     // the reported solution's (the last kept; 0: the unregularised one)
  // "floor", or why the next weight was not kept ("zigzag at 0.02"), or "unregularised does not
  // zigzag" (the unregularised solution is the one reported)
  std::string stopped;
  double regularised_tf_s = 0;  // at the last weight kept
  CollocationSolution unregularised;
  double unregularised_tf_s = 0;
  int unregularised_sign_changes = 0;  // the largest over the controls (NodeSignChanges)
  double relative_tf_difference = 0;   // (tf - unregularised tf) / unregularised tf
};

struct FreeControlResult {
  HermiteSimpson transcription;  // the mesh whose solution is reported (after refinement)
  CollocationSolution solution;
  HermiteSimpson mesh_transcription;  // its 2N mesh check
  CollocationSolution mesh;
  std::vector<int> intervals_tried;
  double mesh_difference = 0;  // |mesh objective - objective| / |objective|
  bool mesh_agrees = false;    // both converged and (feasibility, or within kMeshTolerance)
  // The torque reported, written and verified: the solution's, polished where it missed eps0
  // (polish.steps > 0; polish.z is then the solution with corrected torque nodes).
  CollocationPolish polish;
  bool polished = false;                             // the polish ran on the reported mesh
  std::optional<TimeRegularisation> regularisation;  // the time objective with a weight > 0
  CollocationCheck check;                            // CVODES re-simulation of the interpolated torques (polish.z)
  bool success = false, marginal = false;
  std::string hessian_used, guess;
  std::vector<std::string> control_names;  // tauJ_nm per active joint
  double wall_s = 0;

  static constexpr double kMeshTolerance = 0.01;  // N and 2N optima must agree to 1%
  static constexpr double kPolishTarget = 1e-3;   // the polish aims at this fraction of eps0

  const std::vector<double>& torque_z() const { return polish.z; }  // the reported torque's z

  // One column per control (the quadratic interpolation's knots and midpoints).
  std::string ControlsCsv() const;
  // The report: case, mesh, Ipopt, the mesh check, the verified figures, success and marginal.
  nlohmann::json Json(const Case& c, const FreeControlRequest& request) const;
};

// Throws std::invalid_argument for a request the objective cannot take (no tf for effort, no umax
// for time, either beyond its limit) or a warm start of the wrong size; never for a solver failure
// (the result says).
FreeControlResult SolveFreeControl(const Case& c, const FreeControlRequest& request);

}  // namespace pendubench
