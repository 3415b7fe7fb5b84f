// `pendubench optimal`: the free-control optimum of a case by Hermite-Simpson collocation on Ipopt
// (core/collocation.h), solved at N and, as a mesh check, at 2N intervals, and verified by
// re-simulating the interpolated torques with the CVODES reference (BDF and the Adams check). The
// two-link Pendubot and the n-link chains go through the same chain transcription.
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
#include "experiments/cli/commands.h"
#include "experiments/io/files.h"
#include "experiments/suite/instances.h"
#include "optimizers/collocation_ipopt.h"

namespace pendubench {
namespace {

constexpr double kMeshTolerance = 0.01;  // N and 2N optima must agree to 1%
constexpr double kDefaultTimeGuessS = 2.0;
constexpr int kCoarseIntervals = 25;  // the straight-line guess is first solved on this mesh

// What the collocation functions take from a case: the chain, start and target states (q then q',
// the target at rest) and beta per joint.
struct CollocationInputs {
  ChainParams chain;
  std::vector<double> start, target, beta;
};

CollocationInputs InputsOf(const Case& c) {
  CollocationInputs in;
  in.chain = c.model;
  in.start = c.start_q;
  in.start.insert(in.start.end(), c.start_dq.begin(), c.start_dq.end());
  in.target = c.target_q;
  in.target.resize(2 * c.target_q.size(), 0.0);  // rest at qd (eq. 8)
  in.beta = c.beta;
  return in;
}

// The 2N problem's guess: the N solution's own interpolants on the finer grid.
std::vector<double> Refine(const HermiteSimpson& coarse, const std::vector<double>& z, const HermiteSimpson& fine) {
  const double end = std::nextafter(coarse.tf(z.data()), 0.0);
  return fine.Pack([&](double t, double* x) { coarse.StateAt(z.data(), t, x); },
                   std::function<void(double, double*)>([&](double t, double* u) {
                     for (int j = 0; j < coarse.controls(); ++j) u[j] = coarse.Torque(z.data(), std::min(t, end), j);
                   }),
                   coarse.tf(z.data()));
}

// One column per control: u_nm for the Pendubot (as before chains), tauJ_nm for a chain's active joint J.
std::string ControlsCsv(const HermiteSimpson& t, const std::vector<double>& z, const std::vector<std::string>& names) {
  std::ostringstream s;
  s << "# interpolation: " << HermiteSimpson::kInterpolation
    << " (on each interval the quadratic through u at its knots and midpoint; zero from tf on)\n";
  s << "t_s";
  for (const std::string& name : names) s << "," << name;
  s << ",node\n";
  const double h = t.tf(z.data()) / t.intervals();
  for (int k = 0; k <= t.intervals(); ++k) {
    s << FormatNumber(k * h);
    for (int j = 0; j < t.controls(); ++j) s << "," << FormatNumber(z[t.torque_index(k, j)]);
    s << ",knot\n";
    if (k < t.intervals()) {
      s << FormatNumber((k + 0.5) * h);
      for (int j = 0; j < t.controls(); ++j) s << "," << FormatNumber(z[t.midpoint_torque_index(k, j)]);
      s << ",midpoint\n";
    }
  }
  return s.str();
}

std::string Joined(const std::vector<double>& v) {
  std::ostringstream s;
  for (size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  return s.str();
}

}  // namespace

void AddOptimalCommand(CLI::App& app) {
  struct Args {
    std::string case_file, objective, start_from, instance, out, hessian = "auto";
    double tf_s = 0, umax_nm = 0;
    int intervals = 100, max_intervals = 1600;
    bool json = false, print = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "optimal", "the free-control optimum of a case by Hermite-Simpson collocation on Ipopt, verified by CVODES");
  cmd->add_option("case", args->case_file, "case file (TOML), or a suite file with --instance")->required();
  cmd->add_option("--objective", args->objective, "effort (integral of u^2 at fixed tf), time (min tf), feasible")
      ->required()
      ->check(CLI::IsMember({"effort", "time", "feasible"}));
  cmd->add_option("--tf", args->tf_s, "final time in s (effort, feasible; time: the initial guess)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--umax", args->umax_nm, "torque bound |u| <= umax in N m (required for time)")
      ->check(CLI::PositiveNumber);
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
    const auto started = std::chrono::steady_clock::now();
    const Case c = LoadCaseOrInstance(args->case_file, args->instance);
    const CollocationInputs in = InputsOf(c);
    std::optional<JointHarmonics<double>> fourier;
    if (!args->start_from.empty())
      fourier = c.layout.ExpandJoints(ReadSolutionTheta(args->start_from, c.layout).data());

    CollocationSpec spec;
    spec.intervals = args->intervals;
    spec.objective = CollocationObjectiveFromString(args->objective);
    if (args->umax_nm > 0) spec.umax_nm = args->umax_nm;
    if (args->tf_s > 0) {
      spec.tf_s = args->tf_s;
    } else if (fourier) {
      spec.tf_s = 2 * M_PI / fourier->joint[0].w;  // the warm start's own period
    } else if (spec.objective == CollocationObjective::kTime) {
      spec.tf_s = kDefaultTimeGuessS;
    } else {
      throw std::invalid_argument("optimal: --objective " + args->objective +
                                  " needs --tf (or a --start-from solution whose period it takes)");
    }
    if (spec.objective == CollocationObjective::kTime && !(args->umax_nm > 0))
      throw std::invalid_argument("optimal: --objective time needs --umax (the minimum time is zero without a bound)");
    if (spec.objective == CollocationObjective::kTime) spec.tf_max_s = std::max(spec.tf_max_s, 4 * spec.tf_s);
    spec.start = in.start;
    spec.target = in.target;
    HermiteSimpson transcription = ChainTranscription(in.chain, spec);

    // Newton steps from a feasible Fourier trajectory stay near it; L-BFGS from there can climb to a
    // worse local optimum. From the straight line Newton can land on a spurious high-effort one.
    CollocationSolverOptions solver, near;
    solver.print_level = near.print_level = args->print ? 5 : 0;
    near.hessian = args->hessian == "auto" ? "differenced" : args->hessian;
    solver.hessian = args->hessian != "auto" ? args->hessian : fourier ? "differenced" : "staged";
    std::vector<double> guess;
    if (fourier) {
      guess = ChainFourierGuess(in.chain, transcription, *fourier, spec.tf_s);
    } else if (spec.intervals > kCoarseIntervals) {
      // From the straight line, L-BFGS needs hundreds of iterations at fine meshes: solve a coarse
      // mesh first and start from its interpolants.
      CollocationSpec coarse_spec = spec;
      coarse_spec.intervals = kCoarseIntervals;
      const HermiteSimpson coarse = ChainTranscription(in.chain, coarse_spec);
      const CollocationSolution first =
          SolveCollocation(coarse, ChainStraightLineGuess(in.chain, coarse, spec.tf_s), solver);
      guess = Refine(coarse, first.z, transcription);
    } else {
      guess = ChainStraightLineGuess(in.chain, transcription, spec.tf_s);
    }
    CollocationSolution sol = SolveCollocation(transcription, guess, solver);
    std::string hessian_used = solver.hessian;
    // The verdict rule of Optimizer::Run: both reference figures (BDF and the Adams check) at most
    // eps0; where they straddle eps0 the result is marginal, not a success.
    auto verdict = [&](const CollocationSolution& s, const TerminalReport& v, bool* marginal) {
      const Verdict judged = Judge(v, c.eps0);
      *marginal = s.converged && judged == Verdict::kMarginal;
      return s.converged && judged == Verdict::kSuccess;
    };
    // Mesh refinement: the 2N solve is the mesh check of the N solution; when the N solution's
    // torques miss eps0 in the CVODES check (the scheme's O(h^4) error, not the optimiser), the 2N
    // solution is checked in its place, up to --max-knots intervals.
    std::vector<int> tried;
    HermiteSimpson fine = transcription;
    CollocationSolution mesh;
    CollocationCheck check;
    bool success = false, marginal = false;
    while (true) {
      CollocationSpec fine_spec = transcription.spec();
      fine_spec.intervals = 2 * transcription.intervals();
      fine = ChainTranscription(in.chain, fine_spec);
      mesh = SolveCollocation(fine, Refine(transcription, sol.z, fine), near);
      check = VerifyChainCollocation(in.chain, transcription, sol.z, in.beta, 0.005, ReferenceOptions{});
      success = verdict(sol, check.report, &marginal);
      tried.push_back(transcription.intervals());
      if (success || !mesh.converged || fine.intervals() > args->max_intervals) break;
      transcription = fine;
      sol = mesh;
      hessian_used = near.hessian;
    }
    const TerminalReport& v = check.report;
    const double difference = std::abs(mesh.objective - sol.objective) / std::max(std::abs(sol.objective), 1e-300);
    const bool feasible_only = spec.objective == CollocationObjective::kFeasible;
    const bool mesh_agrees = sol.converged && mesh.converged && (feasible_only || difference <= kMeshTolerance);
    std::vector<std::string> control_names;
    for (int joint : in.chain.active()) control_names.push_back("tau" + std::to_string(joint) + "_nm");

    nlohmann::json j;
    j["case"] = c.name;
    j["links"] = in.chain.links;
    j["active_joints"] = in.chain.active();
    j["objective"] = args->objective;
    j["intervals"] = transcription.intervals();
    j["intervals_tried"] = tried;
    j["interpolation"] = HermiteSimpson::kInterpolation;
    j["tf_s"] = transcription.tf(sol.z.data());
    j["umax_nm"] = std::isfinite(spec.umax_nm) ? nlohmann::json(spec.umax_nm) : nlohmann::json(nullptr);
    j["guess"] = fourier ? args->start_from
                 : spec.intervals > kCoarseIntervals
                     ? "straight_line, solved on " + std::to_string(kCoarseIntervals) + " intervals first"
                     : std::string("straight_line");
    j["objective_value"] = sol.objective;
    j["effort"] = transcription.Effort(sol.z.data());
    j["peak_torque_nm"] = transcription.PeakTorque(sol.z.data());
    j["ipopt"] = {{"status", sol.status},         {"hessian", hessian_used},      {"converged", sol.converged},
                  {"iterations", sol.iterations}, {"max_defect", sol.max_defect}, {"wall_s", sol.wall_s}};
    j["mesh"] = {{"intervals", fine.intervals()}, {"objective_value", mesh.objective}, {"tf_s", fine.tf(mesh.z.data())},
                 {"status", mesh.status},         {"relative_difference", difference}, {"agrees", mesh_agrees}};
    j["verified"] = ReportJson(check.report);
    j["verified"]["ft_check"] = check.report.ft_check;
    j["verified"]["check_method"] = "adams";
    j["eps0"] = c.eps0;
    j["success"] = success;
    j["marginal"] = marginal;
    j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

    if (!args->out.empty()) {
      namespace fs = std::filesystem;
      const fs::path dir(args->out);
      WriteFileAtomic((dir / "controls.csv").string(), ControlsCsv(transcription, sol.z, control_names));
      WriteFileAtomic((dir / "trajectory.csv").string(), TrajectoryCsv(check.samples, SteeringProblem(c)));
      WriteFileAtomic((dir / "report.json").string(), j.dump(2) + "\n");
    }
    if (args->json) {
      std::cout << j.dump() << "\n";
      return;
    }
    std::string refined;
    for (size_t i = 0; i + 1 < tried.size(); ++i)
      refined += (i ? ", " : " (refined from ") + std::to_string(tried[i]) + (i + 2 == tried.size() ? ")" : "");
    std::cout << "optimal " << args->objective << " on " << c.name << ", " << transcription.intervals()
              << " Hermite-Simpson intervals" << refined << ", guess " << j["guess"].get<std::string>() << "\n"
              << "  ipopt      " << sol.status << ", " << sol.iterations << " iterations, max defect " << sol.max_defect
              << ", " << sol.wall_s << " s\n"
              << "  optimum    " << sol.objective << " (tf " << j["tf_s"].get<double>() << " s, effort "
              << j["effort"].get<double>() << ", peak |u| " << j["peak_torque_nm"].get<double>() << " N m)\n"
              << "  mesh 2N    " << mesh.objective << " (" << mesh.status << "), relative difference " << difference
              << (mesh_agrees ? " (agrees)" : " (does NOT agree to 1%)") << "\n"
              << "  verified   ft " << v.ft << " by CVODES BDF, " << v.ft_check << " by Adams (errors "
              << Joined(v.err_q) << " rad; dq " << Joined(v.dq) << " rad/s): "
              << (success    ? "success"
                  : marginal ? "marginal (the figures straddle eps0)"
                             : "NOT a success")
              << " at eps0 " << c.eps0 << "\n";
    if (!check.report.ok) std::cout << "  reference  " << check.report.message << "\n";
    std::cout << "  wall       " << j["wall_s"].get<double>() << " s (every solve, mesh check and CVODES run)\n";
  });
}

}  // namespace pendubench
