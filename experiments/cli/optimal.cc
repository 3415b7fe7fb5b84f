// `pendubench optimal`: the free-control optimum of a case (experiments/optimal/free_control.h: the
// strategy, shared with Python), its files and its printed report.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "core/chain_problem.h"
#include "core/collocation.h"
#include "core/format.h"
#include "experiments/cli/checks.h"
#include "experiments/cli/commands.h"
#include "experiments/io/files.h"
#include "experiments/optimal/free_control.h"
#include "experiments/suite/instances.h"

namespace pendubench {
namespace {

std::string Joined(const std::vector<double>& v) {
  std::ostringstream s;
  for (size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  return s.str();
}

}  // namespace

void AddOptimalCommand(CLI::App& app) {
  struct Args {
    std::string case_file, objective, start_from, instance, out, hessian = "auto";
    double tf_s = 0, umax_nm = 0, regularisation = FreeControlRequest::kDefaultTimeRegularisation;
    int intervals = 100, max_intervals = 1600;
    bool json = false, print = false, no_polish = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "optimal", "the free-control optimum of a case by Hermite-Simpson collocation on Ipopt, verified by CVODES");
  cmd->add_option("case", args->case_file, "case file (TOML), or a suite file with --instance")->required();
  cmd->add_option("--objective", args->objective, "effort (integral of u^2 at fixed tf), time (min tf), feasible")
      ->required()
      ->check(CLI::IsMember({"effort", "time", "feasible"}));
  // Limits checked before any work, as for `simulate --horizon`: the request's own (free_control.h).
  cmd->add_option("--tf", args->tf_s, "final time in s, at most 1000 (effort, feasible; time: the initial guess)")
      ->check(FiniteNumber(0, true, FreeControlRequest::kMaxTimeS));
  cmd->add_option("--umax", args->umax_nm, "torque bound |u| <= umax in N m, at most 1e6 (required for time)")
      ->check(FiniteNumber(0, true, FreeControlRequest::kMaxTorqueNm));
  cmd->add_option(
         "--regularisation", args->regularisation,
         "time: the objective is tf + W sum_j integral (u_j / umax)^2 dt, reached by continuation from 0.1 "
         "down to W, kept at the last weight whose torque does not zigzag (it smooths the singular arcs, whose "
         "torque chatters from node to node; tf grows by at most a factor 1 + W per control); 0: the plain "
         "minimum time (default 1e-3)")
      ->check(FiniteNumber(0, false, 1));
  cmd->add_flag("--no-polish", args->no_polish,
                "do not polish a converged solution that misses eps0 by shooting against the reference");
  cmd->add_option("--knots", args->intervals, "collocation intervals N (N + 1 knots); the mesh check uses 2N")
      ->check(CLI::Range(2, 5000));
  cmd->add_option("--max-knots", args->max_intervals,
                  "mesh refinement: while the CVODES check of the N solution misses eps0, solve at 2N (warm "
                  "started) and check that, up to this many intervals (default 1600; --max-knots N: no refinement)")
      ->check(CLI::Range(2, 5000));
  cmd->add_option("--start-from", args->start_from,
                  "warm start from a Fourier solution file written by `solve` (default: a straight line)");
  cmd->add_option("--instance", args->instance, "the instance of a suite file to use as the case (e.g. targets#3)");
  cmd->add_option("--out", args->out, "folder for controls.csv, trajectory.csv and report.json");
  cmd->add_flag("--json", args->json, "print the report as one JSON object");
  cmd->add_option("--hessian", args->hessian,
                  "Ipopt's Hessian: auto (differenced from a Fourier start and for the 2N check, staged from the "
                  "straight line), staged, differenced, limited-memory (optimizers/collocation_ipopt.h)")
      ->check(CLI::IsMember({"auto", "staged", "differenced", "limited-memory"}));
  cmd->add_flag("--ipopt-output", args->print, "show Ipopt's iteration log");
  cmd->callback([args] {
    const Case c = LoadCaseOrInstance(args->case_file, args->instance);
    FreeControlRequest request;
    request.objective = CollocationObjectiveFromString(args->objective);
    request.tf_s = args->tf_s;
    request.umax_nm = args->umax_nm;
    request.time_regularisation = args->regularisation;
    request.polish = !args->no_polish;
    request.intervals = args->intervals;
    request.max_intervals = args->max_intervals;
    if (!args->start_from.empty()) {
      request.fourier_theta = ReadSolutionTheta(args->start_from, c.layout);
      request.fourier_name = args->start_from;
    }
    request.hessian = args->hessian;
    request.print = args->print;
    const FreeControlResult result = [&] {
      try {
        return SolveFreeControl(c, request);
      } catch (const std::invalid_argument& e) {  // the request's field, in the flags' words
        throw std::invalid_argument(std::string("optimal: --") + e.what());
      }
    }();
    const nlohmann::json j = result.Json(c, request);
    if (!args->out.empty()) {
      namespace fs = std::filesystem;
      const fs::path dir(args->out);
      WriteFileAtomic((dir / "controls.csv").string(), result.ControlsCsv());
      WriteFileAtomic((dir / "trajectory.csv").string(), TrajectoryCsv(result.check.samples, SteeringProblem(c)));
      WriteFileAtomic((dir / "report.json").string(), j.dump(2) + "\n");
    }
    if (args->json) {
      std::cout << j.dump() << "\n";
      return;
    }
    const std::vector<int>& tried = result.intervals_tried;
    const HermiteSimpson& transcription = result.transcription;
    const CollocationSolution& sol = result.solution;
    const CollocationSolution& mesh = result.mesh;
    const TerminalReport& v = result.check.report;
    const bool success = result.success, marginal = result.marginal;
    std::string refined;
    for (size_t i = 0; i + 1 < tried.size(); ++i)
      refined += (i ? ", " : " (refined from ") + std::to_string(tried[i]) + (i + 2 == tried.size() ? ")" : "");
    std::cout << "optimal " << args->objective << " on " << c.name << ", " << transcription.intervals()
              << " Hermite-Simpson intervals" << refined << ", guess " << j["guess"].get<std::string>() << "\n"
              << "  ipopt      " << sol.status << ", " << sol.iterations << " iterations, max defect " << sol.max_defect
              << ", " << sol.wall_s << " s\n"
              << "  optimum    " << sol.objective << " (tf " << j["tf_s"].get<double>() << " s, effort "
              << j["effort"].get<double>() << ", peak |u| " << j["peak_torque_nm"].get<double>() << " N m)\n"
              << (result.regularisation
                      ? "  regularised w " + FormatNumber(result.regularisation->effort_weight) + " (" +
                            result.regularisation->stopped + ")" + ": regularised tf " +
                            FormatNumber(result.regularisation->regularised_tf_s) + " s, unregularised " +
                            FormatNumber(result.regularisation->unregularised_tf_s) + " s (" +
                            result.regularisation->unregularised.status + ", relative difference " +
                            FormatNumber(result.regularisation->relative_tf_difference) + ")\n"
                      : std::string())
              << "  mesh 2N    " << mesh.objective << " (" << mesh.status << "), relative difference "
              << result.mesh_difference << (result.mesh_agrees ? " (agrees)" : " (does NOT agree to 1%)") << "\n"
              << (result.polished
                      ? "  polish     ft " + FormatNumber(result.polish.ft_before) + " -> " +
                            FormatNumber(result.polish.ft_after) + " in " + std::to_string(result.polish.steps) +
                            " Gauss-Newton steps (" + std::to_string(result.polish.reference_runs) +
                            " reference runs, largest torque change " + FormatNumber(result.polish.max_change_nm) +
                            " N m): " + result.polish.stopped + "\n"
                      : std::string())
              << "  verified   ft " << v.ft << " by CVODES BDF, " << v.ft_check << " by Adams (errors "
              << Joined(v.err_q) << " rad; dq " << Joined(v.dq) << " rad/s): "
              << (success    ? "success"
                  : marginal ? "marginal (the figures straddle eps0)"
                             : "NOT a success")
              << " at eps0 " << c.eps0 << "\n";
    if (!v.ok) std::cout << "  reference  " << v.message << "\n";
    std::cout << "  wall       " << j["wall_s"].get<double>() << " s (every solve, mesh check and CVODES run)\n";
  });
}

}  // namespace pendubench
