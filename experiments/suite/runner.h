// The suite runner: a pool of worker threads over the suite's run list (run_list.h), each run's
// row made by the run record (experiments/record/run_record.h, which lists the columns), written
// to runs.csv / trace.csv with manifest.json (manifest.h), resumable and shardable.
//
// Reproducible by construction: each run's seed is a hash of names (run_list.h), each run is
// single-threaded, and the files are sorted into run-list order when the sweep ends (an external
// merge sort, sorted_rows.h: memory does not grow with the suite), so --jobs and --shard change
// only the timing columns (wall_s, cpu_s: the last two of runs.csv; wall_s: the last of trace.csv).
//
// The pieces, one file each: run_list (which runs, their seeds, shards), manifest (what ran and the
// resume check), scheduler (who runs what next; serial-only methods one at a time; progress),
// folder (appends, the folder lock), merge (folders into one), sorted_rows (run-order files).
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "experiments/suite/run_list.h"
#include "experiments/suite/suite.h"

namespace pendubench {

struct RunnerOptions {
  std::string out_dir;
  int jobs = 1;
  Shard shard;
  bool resume = false;
  bool progress = true;                     // progress on stderr
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT): hand out no new run
  std::string command_line;                 // recorded in the manifest
  std::vector<std::string> labels;          // run only these variants' runs (empty: every variant)
};

struct SweepOutcome {
  int shard_runs = 0;    // runs of this shard
  int already_done = 0;  // found complete in runs.csv (resume)
  int finished = 0;      // run now
  int unsuccessful = 0;  // of those, not verified to eps0
  int errors = 0;        // of those, backend_error / numerical_failure
  bool interrupted = false;
  double wall_s = 0;
};

// Runs the suite (this shard of it) into options.out_dir. Refuses (std::invalid_argument) to
// overwrite an existing runs.csv unless resuming, and to resume a different suite or shard.
SweepOutcome RunSweep(const Suite& suite, const RunnerOptions& options);

}  // namespace pendubench
