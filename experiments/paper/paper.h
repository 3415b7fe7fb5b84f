// The paper reproduction job (`pendubench paper`): the paper's PSO runs are a suite
// (experiments/suites/paper.toml: Cases A and B over seeds 1..30, a sweep of the settings the
// paper leaves open) run by the suite runner into the output folder, so it holds runs.csv,
// trace.csv and manifest.json like any run folder (`report`, `--resume`, `merge` and the Python
// loaders read it); then what only the paper has: the printed solution (eq. 24) replayed and
// refined, Case C's closed loop with the disturbance observer (eqs. 20-22), the per-setting table
// (settings.{csv,md,tex}), the trajectories and the job's wall time (job.csv). README.md is made
// from these files by experiments/readme/readme.py results/paper (scripts/reproduce runs it).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

namespace pendubench {

struct PaperJobOptions {
  std::string suite_file = "experiments/suites/paper.toml";  // the PSO runs; lists case_a and case_b
  std::string cases_dir = "experiments/cases";               // case_c.toml
  std::string out_dir = "results/paper";
  int threads = 2;            // runs in parallel (each run is single-threaded)
  bool resume = false;        // finish the suite's runs of an interrupted job (the runner's --resume)
  double sample_dt_s = 0.01;  // spacing of the trajectory CSVs
  std::string command;        // the command line that regenerates the outputs, for manifest.json

  void Validate() const;  // throws std::invalid_argument naming the option
};

// Runs everything and writes out_dir. Progress lines go to `log`. Throws std::invalid_argument
// for bad input (options, case files) and std::runtime_error when a file cannot be written.
void RunPaperJob(const PaperJobOptions& options, std::ostream& log);

}  // namespace pendubench
