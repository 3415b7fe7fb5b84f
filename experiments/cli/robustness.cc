// `pendubench robustness SPEC`: the seeded Monte Carlo of closed loops over model mismatch,
// disturbance families and observer settings (experiments/robustness/robustness.h), from the command
// line into a study folder.
#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>

#include "experiments/cli/commands.h"
#include "experiments/io/files.h"
#include "experiments/robustness/robustness.h"

namespace pendubench {
namespace {

std::atomic<bool> g_robustness_stop{false};
void OnRobustnessSignal(int) { g_robustness_stop.store(true); }

}  // namespace

void AddRobustnessCommand(CLI::App& app) {
  struct Args {
    std::string spec, out;
    int jobs = 1;
    long max_loops = 0;
    bool resume = false, quiet = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "robustness",
      "closed loops of solutions under seeded model mismatch, disturbance families and observer settings; writes "
      "samples.csv (one row per closed loop), summary.csv/.md/.tex (median, 90th percentile and worst per solution "
      "and setting) and manifest.json");
  cmd->footer(
      "Spec (TOML; relative paths from the spec's folder):\n"
      "  runs = \"FOLDER\"                    every verified success of a `pendubench run` folder, and/or\n"
      "  [[solutions]] case = \"CASE.toml\", theta_file = \"SOLUTION.toml\" (instance = \"NAME#K\" with a suite file, "
      "id)\n"
      "  samples = 200, seed = 1, horizon_s = 10, sample_dt_s = 0.01\n"
      "  [mismatch] relative = 0.1          the true arm's a1, a2, a3 (the paper's arm) or each link's m, L, Lc, I\n"
      "                                     (I about the centre of mass; other chains) uniform within +-relative,\n"
      "                                     seeded per (solution, sample)\n"
      "  [[disturbances]] family = none | constant | sinusoid (frequency_rad_s, phase_rad) | noise (cutoff_rad_s,\n"
      "                   components) | impulse (time_s, width_s); magnitudes = [...] N m; joint = 1\n"
      "  observer = [\"off\", \"on\"]           on: the paper's arm only (eqs. 20-22)\n"
      "  gains = [0]                        observer gains c; 0: the rule's, c = margin a3 max|q2'|\n"
      "Same spec, same seed: the same samples.csv and summaries byte for byte, whatever --jobs. Ctrl-C lets the\n"
      "running closed loops finish and exits 130; --resume (or --max-loops, then --resume) completes the folder to\n"
      "the same bytes.");
  cmd->add_option("spec", a->spec, "robustness spec file (TOML)")->required();
  cmd->add_option("--out", a->out,
                  "output folder (default: robustness_out/STEM, STEM the spec file's name without .toml)");
  cmd->add_option("--jobs", a->jobs, "worker threads, one closed loop each")->check(CLI::Range(1, 1024));
  cmd->add_flag("--resume", a->resume, "keep the closed loops already in OUT, run the rest");
  cmd->add_flag("--quiet", a->quiet, "no progress or summary line");
  cmd->add_option("--max-loops", a->max_loops,
                  "run at most this many of the missing closed loops, leaving the folder to --resume")
      ->check(CLI::Range(0L, 100000000L));
  cmd->callback([a] {
    const RobustnessSpec spec = LoadRobustnessSpec(a->spec);
    RobustnessOptions o;
    o.out = a->out.empty() ? "robustness_out/" + std::filesystem::path(a->spec).stem().string() : a->out;
    CheckOutputFolder(o.out, "--out");
    o.jobs = a->jobs;
    o.resume = a->resume;
    o.quiet = a->quiet;
    o.max_loops = a->max_loops;
    o.command = "pendubench robustness " + a->spec + " --out " + o.out + " --jobs " + std::to_string(o.jobs) +
                (a->resume ? " --resume" : "") +
                (a->max_loops > 0 ? " --max-loops " + std::to_string(a->max_loops) : std::string());
    o.stop = &g_robustness_stop;
    g_robustness_stop.store(false);
    std::signal(SIGINT, OnRobustnessSignal);
    std::signal(SIGTERM, OnRobustnessSignal);
    const long missing = RunRobustness(spec, o);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    if (missing > 0 && g_robustness_stop.load()) throw CLI::RuntimeError("interrupted", 130);
  });
}

}  // namespace pendubench
