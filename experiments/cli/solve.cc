#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include "core/case.h"
#include "core/objective.h"
#include "core/problem.h"
#include "experiments/cli/checks.h"
#include "experiments/cli/commands.h"
#include "experiments/io/files.h"
#include "experiments/suite/instances.h"
#include "optimizers/optimizer.h"

namespace pendubench {
namespace {

OptionMap ParseSets(const std::vector<std::string>& sets) {
  OptionMap m;
  for (const std::string& s : sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--set '" + s + "': expected key=value");
    m[s.substr(0, eq)] = s.substr(eq + 1);
  }
  return m;
}

}  // namespace

void AddSolveCommand(CLI::App& app) {
  struct Args {
    std::string case_file, instance, optimizer = "pso", out, start, polish = "default";
    std::vector<std::string> sets;
    uint64_t seed = 1;
    long budget = 200000;
    double wall_s = 0;
    int threads = 1;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("solve", "run one optimizer on a case and verify its best point");
  cmd->add_option("case", args->case_file, "case file (TOML), or a suite file with --instance")->required();
  cmd->add_option("--instance", args->instance, "the instance of a suite file to use as the case (e.g. targets#3)");
  cmd->add_option("--optimizer", args->optimizer, "registered optimizer (see `pendubench optimizers`)");
  cmd->add_option("--set", args->sets, "optimizer option key=value (repeatable)");
  cmd->add_option(
         "--seed", args->seed,
         "random seed; a method that takes a start begins at the seeded uniform point of the box, as `run` does")
      ->check(SeedText());
  cmd->add_option("--budget", args->budget, "rollout cost budget (Jacobians count n + 1); 0 = none")
      ->check(IntegerIn(0, INT64_MAX));
  cmd->add_option("--wall", args->wall_s, "wall-time budget in s; 0 = none")
      ->check(FiniteNumber(0, false, std::numeric_limits<double>::max()));
  cmd->add_option("--threads", args->threads, "threads for population evaluation")->check(CLI::Range(1, 256));
  cmd->add_option(
      "--start", args->start,
      "starting point for methods that take one (theta, comma-separated, inside the box); refused by the others");
  cmd->add_option("--out", args->out, "folder for solution.toml, report.json and trajectory.csv");
  cmd->add_flag("--json", args->json, "print the result as one JSON object");
  cmd->add_option("--polish", args->polish,
                  "the reference polish of a point whose verification misses eps0 (core/polish.h): on, off, or "
                  "default (the optimizer's: on for portfolio)")
      ->check(CLI::IsMember({"on", "off", "default"}));
  cmd->footer(
      "theta: the case's free controller parameters in the order w, A1..AD, phi1..phiD, fixed ones left out\n"
      "(the paper's layout, D = 4 with phi1 = 0: w, A1, A2, A3, A4, phi2, phi3, phi4; `simulate --json`\n"
      "names them for a case). Start: --start if given, else the uniform point of the box drawn from\n"
      "--seed (DrawUniformStart), the same point `run` gives that seed. Budget: --budget 200000 rollouts\n"
      "by default (a Jacobian counts n + 1), --wall none.");
  cmd->callback([args] {
    namespace fs = std::filesystem;
    if (!args->out.empty()) {  // refused before any work, not after the search
      CheckOutputFolder(args->out, "--out");
      for (const char* name : {"solution.toml", "report.json", "trajectory.csv"})
        CheckOutputFile((fs::path(args->out) / name).string(), "--out");
    }
    const Case c = LoadCaseOrInstance(args->case_file, args->instance);
    const SteeringProblem problem(c);
    const std::unique_ptr<Optimizer> optimizer = MakeOptimizer(args->optimizer, ParseSets(args->sets));
    if (args->budget == 0 && args->wall_s == 0)
      throw std::invalid_argument("solve: give a --budget or a --wall limit (both 0 would never stop)");
    Budget budget{args->budget, args->wall_s, c.eps0};
    if (args->polish != "default") budget.polish = args->polish == "on";
    optimizer->CheckSetup(problem, budget);  // set-up errors exit 2 before any work
    RunContext run;
    run.seed = args->seed;
    if (!args->start.empty()) {
      if (!optimizer->takes_start())
        throw std::invalid_argument("--start: " + args->optimizer +
                                    " samples the box and takes no start (methods that take one are marked "
                                    "'takes a start' by `pendubench optimizers`)");
      run.start = ParseThetaList(args->start, c.layout, "--start");
      try {
        ValidateStart(problem, *run.start);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("--" + std::string(e.what()));
      }
    }
    ThreadPool pool(args->threads);
    Objective objective(problem, budget, &pool);
    const Result result = optimizer->Run(objective, run);
    if (!args->out.empty() && !result.theta.empty()) {
      const fs::path dir(args->out);
      WriteFileAtomic((dir / "solution.toml").string(),
                      SolutionToml(c, args->optimizer, args->seed, result.theta, result.verified));
      WriteFileAtomic((dir / "report.json").string(), ResultJson(result, c.layout).dump(2) + "\n");
      WriteFileAtomic((dir / "trajectory.csv").string(),
                      TrajectoryCsv(problem.Trajectory(result.theta, true, 0.0, 0.005), problem));
    }
    if (args->json) {
      std::cout << ResultJson(result, c.layout).dump() << "\n";
    } else {
      std::cout << args->optimizer << " on " << c.name << " (seed " << args->seed << ")\n"
                << "fidelity " << static_cast<const SteeringProblem&>(objective.problem()).fidelity().Describe() << "\n"
                << result.BriefReport() << "\n"
                << "polish " << (result.polish ? "on" : "off") << ": " << result.polish_steps << " steps, cost "
                << result.polish_cost << "\n";
    }
  });
}

void AddOptimizersCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("optimizers", "list the registered optimizers and their options");
  cmd->callback([] {
    for (const OptimizerInfo& o : RegisteredOptimizers()) {
      std::cout << o.name << "  [" << o.family << "]  " << o.description << "\n    needs: bounds "
                << (o.needs_bounds ? "yes" : "no") << ", gradient " << (o.uses_gradient ? "yes" : "no")
                << ", constraints " << (o.uses_constraints ? "yes" : "no") << (o.local ? ", takes a start" : "")
                << (o.serial_only ? ", one solve at a time per process" : "") << "\n";
      for (const OptionDoc& d : o.options)
        std::cout << "    " << d.name << " (" << d.type << ", default " << d.default_value << "): " << d.help << "\n";
    }
  });
}

}  // namespace pendubench
