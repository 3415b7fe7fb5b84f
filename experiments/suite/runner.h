// The suite runner: the run list (instances x variants x repetitions, in that order; variants added
// after loading follow in a second such block), a pool of worker threads over runs, runs.csv /
// trace.csv / manifest.json, resume, shards and merge.
//
// Reproducible by construction: run i's seed is HashStrings({suite, case, instance, label,
// repetition}) (FNV-1a 64 + SplitMix64 finaliser), each run is single-threaded, and the files are
// sorted into run-list order when the sweep ends (an external merge sort, experiments/suite/sorted_rows.h:
// memory does not grow with the suite), so --jobs and --shard change only the timing
// columns (wall_s, cpu_s: the last two of runs.csv; wall_s: the last of trace.csv).
//
// runs.csv columns (one row per finished run; empty where a value does not exist):
//   run              index in the suite's run list (0-based)
//   suite, group     the suite's name; the statistics group of the instance
//   case, instance   the listed case's or generator's name; 0 for a listed case, k for NAME#k
//   label, optimizer the variant's label and the registered optimizer
//   repetition, seed 0-based repetition; the run's seed
//   dimension, eps0  free parameters n; the success threshold on the verified ft
//   status, success  Status name (core statuses, or backend_error for an exception); 1 if both verified figures <= eps0
//   ft               best ft by the fast integrator
//   verified_ft, err_q1, err_q2, dq1, dq2, tf_s   the reference integrator's report of the best point
//   w, A1..AD, phi1..phiD   the best point's harmonic parameters (fixed ones too); D the largest in the suite
//                    (empty for a chain case with several series: its parameters have the named columns below)
//   err_q3..err_qN, dq3..dqN, then A1_1.., phi1_1.., ...   only in suites with n-link chains: joints 3..N of
//                    the widest chain (err_q1, err_q2, dq1, dq2 above are joints 1 and 2), then one column per
//                    parameter name of the cases with a series per active joint (Aj_i, phij_i), empty elsewhere
//   rollouts, derivative_rollouts, cost   the Objective's counts (cost = rollouts + (n + 1) derivative_rollouts)
//   peak_torque_nm, effort   max |u| and the integral of u^2 over [0, tf]
//   backend_code     the library's code
//   verified_ft_check   ft by the reference's check setting (Adams-Moulton; verified_ft is BDF)
//   marginal         1 if verified_ft and verified_ft_check straddle eps0 (then success is 0)
//   ended_at         where an unsuccessful run ended (experiments/analysis/anatomy.h): error,
//                    low_energy_basin, bound:NAMES or elsewhere; empty for a success or a marginal run
//   message          the stop reason (CSV-quoted)
//   fast_error       SteeringProblem::FastError at the best point: above kFastErrorTolerance (1e-6) the
//                    fast figure the optimizer saw is not trusted there (the verified one decides)
//   wall_s, cpu_s    timing (last, so that a comparison can drop them); cpu_s is the worker thread's
//                    CPU time for the run, verification included
// trace.csv columns: run, rollouts, derivative_rollouts, cost, ft, wall_s (the Objective's anytime
// trace: improvements of at least 10% and the final point).
//
// Serial-only optimizers (OptimizerInfo::serial_only, e.g. Ipopt whose linear solver is not
// thread-safe): the scheduler hands out at most one such run at a time; the other workers keep
// taking parallel runs meanwhile and wait only when nothing else is left.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "experiments/suite/suite.h"

namespace pendubench {

struct RunSpec {
  int index = 0;     // in the full run list
  int instance = 0;  // into Suite::instances
  int variant = 0;   // into Suite::variants
  int repetition = 0;
  uint64_t seed = 0;
};

uint64_t RunSeed(const std::string& suite, const std::string& case_name, int instance, const std::string& label,
                 int repetition);
std::vector<RunSpec> MakeRunList(const Suite& suite);

// --shard K/N (1 <= K <= N): the runs with index % N == K - 1.
struct Shard {
  int k = 1, n = 1;
  bool Takes(int index) const { return index % n == k - 1; }
  std::string ToString() const { return std::to_string(k) + "/" + std::to_string(n); }
};
Shard ParseShard(const std::string& text);  // throws std::invalid_argument

std::vector<std::string> RunsCsvHeader(const Suite& suite);
extern const char* const kTraceCsvHeader;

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

// Joins shards' folders into out_dir: same suite hash, same header, no run twice; rows in run order.
// Folders that ran different variants of one suite file (the C++ and the Python optimizers) merge
// too: the manifest lists every folder's variants.
void MergeRuns(const std::vector<std::string>& dirs, const std::string& out_dir);

// CSV helpers shared with the report.
std::string CsvField(const std::string& s);                      // quotes when needed
std::vector<std::string> SplitCsvLine(const std::string& line);  // one line, RFC 4180 quoting
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const;  // -1 if absent
};
CsvTable ReadCsv(const std::string& path);  // throws std::runtime_error

}  // namespace pendubench
