#include <iostream>
#include <memory>

#include "experiments/cli/checks.h"
#include "experiments/cli/commands.h"
#include "experiments/io/files.h"
#include "experiments/paper/paper.h"

namespace pendubench {

void AddPaperCommand(CLI::App& app) {
  auto o = std::make_shared<PaperJobOptions>();
  CLI::App* cmd = app.add_subcommand("paper", "reproduce the paper: Cases A, B and C into results/paper/");
  cmd->add_option("--cases", o->cases_dir, "folder with case_a.toml, case_b.toml, case_c.toml");
  cmd->add_option("--out", o->out_dir, "output folder");
  cmd->add_option("--seeds", o->seeds, "PSO runs per case with the paper's settings")->check(IntegerIn(1, 100000));
  cmd->add_option("--budget", o->budget, "rollouts per PSO run")->check(IntegerIn(1, INT64_MAX));
  cmd->add_option("--sweep-seeds", o->sweep_seeds, "runs per setting of the Case A settings sweep; 0 = no sweep")
      ->check(IntegerIn(0, 100000));
  cmd->add_option("--sweep-budget", o->sweep_budget, "rollouts per sweep run")->check(IntegerIn(1, INT64_MAX));
  cmd->add_option("--threads", o->threads, "runs in parallel (each run is single-threaded)")->check(IntegerIn(1, 1024));
  cmd->add_option("--sample-dt", o->sample_dt_s, "spacing of the trajectory CSVs in s")
      ->check(FiniteNumber(0, true, 0.1));
  cmd->callback([o, cmd] {
    CheckOutputFolder(o->out_dir, "--out");
    std::string line = "pendubench paper";
    for (const CLI::Option* opt : cmd->get_options())
      if (opt->count() > 0 && opt->get_name() != "--help") line += " " + opt->get_name() + " " + opt->as<std::string>();
    o->command = line;
    RunPaperJob(*o, std::cerr);
  });
}

}  // namespace pendubench
