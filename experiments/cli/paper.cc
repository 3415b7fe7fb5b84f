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
  cmd->add_option("--suite", o->suite_file,
                  "the PSO runs: a suite file listing case_a and case_b with a variant labelled paper "
                  "(default experiments/suites/paper.toml)");
  cmd->add_option("--cases", o->cases_dir, "folder with case_c.toml");
  cmd->add_option("--out", o->out_dir, "output folder (a run folder of the suite, plus the paper's tables)");
  cmd->add_option("--threads", o->threads, "runs in parallel (each run is single-threaded)")->check(IntegerIn(1, 1024));
  cmd->add_flag("--resume", o->resume, "finish the suite's runs of an interrupted job, then write everything");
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
