// The paper reproduction job (`pendubench paper`): Cases A and B solved by the paper's PSO over many
// seeds, a small sweep of the settings the paper leaves open, the printed solution (eq. 24)
// replayed and refined, Case C's closed loop with the disturbance observer (eqs. 20-22), and every
// table, trajectory and the README of results/paper/ written from those numbers.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

namespace pendubench {

struct PaperJobOptions {
  std::string cases_dir = "experiments/cases";  // case_a.toml, case_b.toml, case_c.toml
  std::string out_dir = "results/paper";
  int seeds = 30;             // PSO runs per case with the paper's settings (seeds 1..seeds)
  long budget = 80000;        // rollouts per PSO run, Cases A and B
  int sweep_seeds = 6;        // runs per alternative setting in the Case A settings sweep (0: no sweep)
  long sweep_budget = 80000;  // rollouts per sweep run
  int threads = 2;            // runs in parallel (each run is single-threaded)
  double sample_dt_s = 0.01;  // spacing of the trajectory CSVs
  std::string command;        // the command line that regenerates the outputs, for the README

  void Validate() const;  // throws std::invalid_argument naming the option
};

// Runs everything and writes out_dir. Progress lines go to `log`. Throws std::invalid_argument
// for bad input (options, case files) and std::runtime_error when a file cannot be written.
void RunPaperJob(const PaperJobOptions& options, std::ostream& log);

}  // namespace pendubench
