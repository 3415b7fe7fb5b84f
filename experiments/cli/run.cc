// `pendubench run`, `report` and `merge`: suites to runs.csv, runs.csv to tables and figures.
#include <csignal>
#include <iostream>
#include <memory>

#include "experiments/analysis/report.h"
#include "experiments/cli/commands.h"
#include "experiments/io/files.h"
#include "experiments/suite/merge.h"
#include "experiments/suite/runner.h"
#include "experiments/suite/suite.h"

namespace pendubench {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnRunSignal(int) {
  g_stop.store(true);
  // A second Ctrl-C kills at once (finished rows are on disk; --resume picks up the rest).
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace

void AddRunCommands(CLI::App& app) {
  struct RunArgs {
    std::string suite, out, shard = "1/1";
    int jobs = 0;
    bool resume = false, quiet = false;
  };
  auto a = std::make_shared<RunArgs>();
  CLI::App* run = app.add_subcommand("run", "run every (instance, optimizer variant, repetition) of a suite");
  run->add_option("suite", a->suite, "suite file (TOML)")->required();
  run->add_option("--jobs", a->jobs, "worker threads, one run each (default: the suite's threads)")
      ->check(CLI::Range(1, 1024));
  run->add_option("--shard", a->shard, "K/N: only the runs with index % N == K - 1");
  run->add_option("--out", a->out, "output folder (default: the suite's output)");
  run->add_flag("--resume", a->resume, "skip runs already complete in OUT/runs.csv, run the rest");
  run->add_flag("--quiet", a->quiet, "no progress on stderr");
  run->callback([a] {
    const Suite suite = LoadSuite(a->suite);
    RunnerOptions o;
    o.out_dir = a->out.empty() ? suite.output : a->out;
    CheckOutputFolder(o.out_dir, a->out.empty() ? "output (the suite's)" : "--out");
    o.jobs = a->jobs > 0 ? a->jobs : suite.threads;
    o.shard = ParseShard(a->shard);
    o.resume = a->resume;
    o.progress = !a->quiet;
    o.stop = &g_stop;
    o.command_line = "pendubench run " + a->suite + " --jobs " + std::to_string(o.jobs) + " --shard " + a->shard +
                     " --out " + o.out_dir + (a->resume ? " --resume" : "");
    g_stop.store(false);
    std::signal(SIGINT, OnRunSignal);
    std::signal(SIGTERM, OnRunSignal);
    const SweepOutcome r = RunSweep(suite, o);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    std::cerr << "run: " << r.finished << " runs finished (" << r.unsuccessful << " unsuccessful, " << r.errors
              << " errors), " << r.already_done << " already done, " << r.shard_runs << " in shard "
              << o.shard.ToString() << ", " << r.wall_s << " s; results in " << o.out_dir << "\n";
    if (r.interrupted) throw CLI::RuntimeError("interrupted", 130);
  });

  auto report_dir = std::make_shared<std::string>();
  auto no_figures = std::make_shared<bool>(false);
  CLI::App* report = app.add_subcommand("report", "statistics, tables and figures from a run folder");
  report->add_option("dir", *report_dir, "folder with runs.csv, trace.csv, manifest.json")->required();
  report->add_flag("--no-figures", *no_figures, "skip the matplotlib figures");
  report->callback([report_dir, no_figures] {
    ReportOptions o;
    o.figures = !*no_figures;
    const ReportOutcome r = WriteReport(*report_dir, o);
    std::cerr << "report: " << r.files.size() << " files in " << *report_dir << "\n";
    if (!r.figures_note.empty()) std::cerr << "report: " << r.figures_note << "\n";
  });

  struct MergeArgs {
    std::vector<std::string> dirs;
    std::string out;
  };
  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge = app.add_subcommand("merge", "join shards' run folders into one");
  merge->add_option("dirs", m->dirs, "shard folders")->required();
  merge->add_option("--out", m->out, "merged folder")->required();
  merge->callback([m] {
    CheckOutputFolder(m->out, "--out");
    MergeRuns(m->dirs, m->out);
  });
}

}  // namespace pendubench
