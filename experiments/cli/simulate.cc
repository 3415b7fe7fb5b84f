#include <iostream>
#include <memory>

#include "core/case.h"
#include "core/problem.h"
#include "experiments/cli/commands.h"
#include "experiments/io/files.h"

namespace pendubench {

void AddSimulateCommand(CLI::App& app) {
  struct Args {
    std::string case_file, theta, theta_file, out;
    bool reference = false, json = false;
    double horizon_s = 0, sample_dt = 0.01;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("simulate", "replay one controller on a case and print the terminal report");
  cmd->add_option("case", args->case_file, "case file (TOML)")->required();
  auto* theta = cmd->add_option("--theta", args->theta, "free parameters in the layout's order, comma-separated");
  auto* file = cmd->add_option("--theta-file", args->theta_file, "a solution file written by `solve`");
  theta->excludes(file);
  cmd->add_flag("--reference", args->reference, "use the CVODES reference integrator (default: the fast fixed-step one)");
  cmd->add_flag("--json", args->json, "print the report as one JSON object");
  cmd->add_option("--horizon", args->horizon_s, "simulate to this time in s (torque zero after tf; reference)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--sample-dt", args->sample_dt, "trajectory sample spacing in s for the reference")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", args->out, "write the trajectory to this CSV file");
  cmd->callback([args] {
    const Case c = LoadCase(args->case_file);
    const SteeringProblem problem(c);
    std::vector<double> theta;
    if (!args->theta.empty()) {
      theta = ParseThetaList(args->theta, c.layout);
    } else if (!args->theta_file.empty()) {
      theta = ReadSolutionTheta(args->theta_file, c.layout);
    } else if (c.paper_solution) {
      theta = c.layout.ThetaFromFull(*c.paper_solution);
    } else {
      throw std::invalid_argument("simulate: give --theta or --theta-file (the case has no paper solution)");
    }
    // A horizon past tf needs the reference integrator: the fast one covers exactly [0, tf].
    const bool reference = args->reference || args->horizon_s > 0;
    TerminalReport report = reference ? problem.Verify(theta) : problem.Evaluate(theta);
    std::string csv;
    if (!args->out.empty()) {
      csv = problem.chain()
                ? ChainTrajectoryCsv(problem.chain()->Trajectory(theta, reference, args->horizon_s, args->sample_dt,
                                                                 problem.reference_options()),
                                     *problem.chain())
                : TrajectoryCsv(problem.Trajectory(theta, reference, args->horizon_s, args->sample_dt), problem.model());
      WriteFileAtomic(args->out, csv);
    }
    if (args->json) {
      nlohmann::json j = ReportJson(report);
      j["case"] = c.name;
      j["theta"] = ThetaJson(c.layout, theta);
      std::cout << j.dump() << "\n";
    } else {
      std::cout << ReportText(report, c);
      if (!args->out.empty()) std::cout << "trajectory  " << args->out << "\n";
    }
  });
}

}  // namespace pendubench
