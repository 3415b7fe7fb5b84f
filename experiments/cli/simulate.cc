#include <cmath>
#include <iostream>
#include <memory>

#include "core/case.h"
#include "core/problem.h"
#include "experiments/cli/checks.h"
#include "experiments/cli/commands.h"
#include "experiments/io/files.h"
#include "experiments/suite/instances.h"

namespace pendubench {
namespace {

// Limits checked before any work: a reference run's cost grows with the horizon, a trajectory's
// memory with its sample count.
constexpr double kMaxHorizonS = 1000;
constexpr double kMaxSamples = 1e6;

// The closed loop of the case's disturbance and observer (SteeringProblem::SimulateClosedLoop).
void PrintClosedLoop(const SteeringProblem& problem, const std::vector<double>& theta, bool observer, bool disturbance,
                     bool mismatch, double horizon_s, double sample_dt, const std::string& out, bool json) {
  const Case& c = problem.problem_case();
  const SteeringProblem::ClosedLoopRun run =
      problem.SimulateClosedLoop(theta, {disturbance, observer, std::nullopt, horizon_s, sample_dt, mismatch});
  if (!out.empty()) WriteFileAtomic(out, TrajectoryCsv(run.samples, problem));
  if (json) {
    nlohmann::json j = ReportJson(run.at_tf);
    j["case"] = c.name;
    j["theta"] = ThetaJson(c.layout, theta);
    j["closed_loop"] = ClosedLoopJson(c, run);
    std::cout << j.dump() << "\n";
    return;
  }
  std::cout << ReportText(run.at_tf, c);
  std::cout << "closed loop d1 " << (run.disturbance ? "on" : "off") << ", observer "
            << (run.observer
                    ? "on, c = " + FormatNumber(run.gain, NumberStyle::kGeneral, 4) + " (" + run.gain_from + ")"
                    : std::string("off"))
            << (run.mismatch ? ", true arm a1, a2, a3 x (1 + " + FormatNumber(c.mismatch[0]) + ", " +
                                   FormatNumber(c.mismatch[1]) + ", " + FormatNumber(c.mismatch[2]) + ")"
                             : std::string())
            << "\n";
  std::cout << "horizon     " << FormatNumber(run.horizon_s, NumberStyle::kFixed, 3) << " s: q";
  for (double q : run.at_horizon.q) std::cout << " " << FormatNumber(q, NumberStyle::kFixed, 6);
  std::cout << " rad, q'";
  for (double dq : run.at_horizon.dq) std::cout << " " << FormatNumber(dq, NumberStyle::kScientific, 3);
  std::cout << " rad/s, ft " << FormatNumber(run.at_horizon.ft, NumberStyle::kScientific, 3) << "\n"
            << "after tf    largest angle error " << FormatNumber(run.max_angle_error_after_tf, NumberStyle::kFixed, 4)
            << " rad\n";
  if (!out.empty()) std::cout << "trajectory  " << out << "\n";
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  struct Args {
    std::string case_file, instance, theta, theta_file, out, observer = "case";
    bool reference = false, json = false, no_disturbance = false, no_mismatch = false;
    double horizon_s = 0, sample_dt = 0.01;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("simulate", "replay one controller on a case and print the terminal report");
  cmd->add_option("case", args->case_file, "case file (TOML), or a suite file with --instance")->required();
  cmd->add_option("--instance", args->instance, "the instance of a suite file to use as the case (e.g. targets#3)");
  auto* theta = cmd->add_option("--theta", args->theta, "free parameters in the layout's order, comma-separated");
  auto* file = cmd->add_option("--theta-file", args->theta_file, "a solution file written by `solve`");
  theta->excludes(file);
  cmd->add_flag("--reference", args->reference,
                "use the reference: the report by the verification pair, the trajectory by CVODES BDF "
                "(default: the fast fixed-step integrator)");
  cmd->add_flag("--json", args->json, "print the report as one JSON object");
  cmd->add_option("--horizon", args->horizon_s,
                  "simulate to this time in s, at most 1000 (torque zero after tf; reference)")
      ->check(FiniteNumber(0, false, kMaxHorizonS));
  cmd->add_option("--sample-dt", args->sample_dt,
                  "trajectory sample spacing in s for the reference (at most 1e6 samples)")
      ->check(FiniteNumber(0, true, kMaxHorizonS));
  cmd->add_option("--out", args->out, "write the trajectory to this CSV file");
  cmd->add_option("--observer", args->observer,
                  "the disturbance observer of eqs. 20-22 (the paper's arm): on, off, or case (default: on where "
                  "the case has an [observer] section)")
      ->check(CLI::IsMember({"case", "on", "off"}));
  cmd->add_flag("--no-disturbance", args->no_disturbance, "leave out the case's [disturbance] d1(t)");
  cmd->add_flag("--no-mismatch", args->no_mismatch, "integrate the nominal arm, not the case's [mismatch] true one");
  cmd->footer(
      "A case with [disturbance], [observer] or [mismatch] (Case C), or --observer on, is simulated in closed loop by "
      "the "
      "reference: the report at tf, then the state at the horizon (--horizon, else the case's [simulation] horizon) "
      "and the largest angle error after tf; the trajectory has d1 and the observer's estimates.");
  cmd->callback([args] {
    if (!args->out.empty()) CheckOutputFile(args->out, "--out");
    const Case c = LoadCaseOrInstance(args->case_file, args->instance);
    const SteeringProblem problem(c);
    std::vector<double> theta;
    if (!args->theta.empty()) {
      theta = ParseThetaList(args->theta, c.layout);
      CheckThetaInBounds(theta, c.layout, "--theta");
    } else if (!args->theta_file.empty()) {
      theta = ReadSolutionTheta(args->theta_file, c.layout);  // checks the bounds
    } else if (c.paper_solution) {
      theta = c.layout.ThetaFromFull(*c.paper_solution);  // checked against the bounds at load
    } else {
      throw std::invalid_argument("simulate: give --theta or --theta-file (the case has no paper solution)");
    }
    const bool observer = args->observer == "on" || (args->observer == "case" && c.observer.enabled);
    if (problem.disturbed() || observer) {
      PrintClosedLoop(problem, theta, observer, !args->no_disturbance, !args->no_mismatch, args->horizon_s,
                      args->sample_dt, args->out, args->json);
      return;
    }
    // A horizon past tf needs the reference integrator: the fast one covers exactly [0, tf].
    const bool reference = args->reference || args->horizon_s > 0;
    if (reference && !args->out.empty()) {
      const double tf_s = 2 * M_PI / c.layout.ExpandJoints(theta.data()).joint[0].w;
      const double samples = std::max(args->horizon_s, tf_s) / args->sample_dt;
      if (samples > kMaxSamples)
        throw std::invalid_argument(
            "--sample-dt: " + FormatNumber(args->sample_dt) + " s gives " +
            std::to_string(static_cast<long long>(std::ceil(samples))) + " samples; allowed: at most " +
            std::to_string(static_cast<long long>(kMaxSamples)) + " (a larger --sample-dt or a shorter --horizon)");
    }
    TerminalReport report = reference ? problem.Verify(theta) : problem.Evaluate(theta);
    // The fast figure comes with its check against twice the steps; the reference needs none.
    const bool checked = !reference;
    const double fast_error = checked ? problem.FastError(theta) : 0.0;
    const bool trusted = fast_error <= SteeringProblem::kFastErrorTolerance;
    if (!args->out.empty())
      WriteFileAtomic(args->out,
                      TrajectoryCsv(problem.Trajectory(theta, reference, args->horizon_s, args->sample_dt), problem));
    if (args->json) {
      nlohmann::json j = ReportJson(report);
      j["case"] = c.name;
      j["theta"] = ThetaJson(c.layout, theta);
      if (checked) {
        j["fast_error"] = fast_error;
        j["fast_trusted"] = trusted;
      }
      j["steps"] = problem.steps();
      j["fidelity"] = problem.fidelity().Describe();
      std::cout << j.dump() << "\n";
    } else {
      std::cout << ReportText(report, c);
      std::cout << "fidelity    " << problem.fidelity().Describe() << "\n";
      if (checked)
        std::cout << "fast check  " << FormatNumber(fast_error, NumberStyle::kScientific, 1)
                  << " against twice the steps (tolerance " << FormatNumber(SteeringProblem::kFastErrorTolerance)
                  << (trusted ? "): trusted\n" : "): NOT TRUSTED, check with --reference or more integrator.steps\n");
      if (!args->out.empty()) std::cout << "trajectory  " << args->out << "\n";
    }
    if (!report.ok) {
      std::cerr << "pendubench: simulate: the simulation failed: " << report.message << "\n";
      throw CLI::RuntimeError(1);
    }
  });
}

}  // namespace pendubench
