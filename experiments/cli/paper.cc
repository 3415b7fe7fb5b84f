#include <iostream>
#include <memory>

#include "experiments/cli/commands.h"
#include "experiments/paper/paper.h"

namespace pendubench {

void AddPaperCommand(CLI::App& app) {
  auto o = std::make_shared<PaperJobOptions>();
  CLI::App* cmd = app.add_subcommand("paper", "reproduce the paper: Cases A, B and C into results/paper/");
  cmd->add_option("--cases", o->cases_dir, "folder with case_a.toml, case_b.toml, case_c.toml");
  cmd->add_option("--out", o->out_dir, "output folder");
  cmd->add_option("--seeds", o->seeds, "PSO runs per case with the paper's settings");
  cmd->add_option("--budget", o->budget, "rollouts per PSO run");
  cmd->add_option("--sweep-seeds", o->sweep_seeds, "runs per setting of the Case A settings sweep; 0 = no sweep");
  cmd->add_option("--sweep-budget", o->sweep_budget, "rollouts per sweep run");
  cmd->add_option("--threads", o->threads, "runs in parallel (each run is single-threaded)");
  cmd->add_option("--sample-dt", o->sample_dt_s, "spacing of the trajectory CSVs in s");
  cmd->callback([o, cmd] {
    std::string line = "pendubench paper";
    for (const CLI::Option* opt : cmd->get_options())
      if (opt->count() > 0 && opt->get_name() != "--help") line += " " + opt->get_name() + " " + opt->as<std::string>();
    o->command = line;
    RunPaperJob(*o, std::cerr);
  });
}

}  // namespace pendubench
