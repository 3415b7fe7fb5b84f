#include "experiments/suite/runner.h"

#include <chrono>
#include <ctime>
#include <deque>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <thread>

#include "core/objective.h"
#include "core/problem.h"
#include "experiments/io/files.h"
#include "experiments/record/csv.h"
#include "experiments/record/run_record.h"
#include "experiments/suite/folder.h"
#include "experiments/suite/manifest.h"
#include "experiments/suite/scheduler.h"
#include "experiments/suite/sorted_rows.h"
#include "optimizers/optimizer.h"

namespace pendubench {

namespace {

namespace fs = std::filesystem;

// CPU time of the calling thread: a run is single-threaded on its worker.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// What one run leaves behind: its runs.csv row and its trace.csv rows.
struct RunRows {
  std::string run_row;
  std::string trace_rows;
  bool success = false, error = false;
};

RunRows ExecuteRun(const Suite& suite, const RunRecordColumns& record, const RunSpec& spec) {
  const Case& c = suite.instances[spec.instance].problem_case;
  const OptimizerVariant& var = suite.variants[spec.variant];
  RunFacts facts;
  facts.id = IdentityOf(suite, spec);
  facts.problem_case = &c;
  RunRows out;
  Result r;
  try {
    const SteeringProblem problem(c);
    const std::unique_ptr<Optimizer> optimizer = MakeOptimizer(var.optimizer, var.options);
    Budget budget{suite.MaxCost(var, static_cast<int>(problem.bounds().lower.size())), suite.max_wall_s, c.eps0};
    budget.polish = var.polish;
    Objective objective(problem, budget, nullptr);
    RunContext run;  // a method that takes a start gets DrawUniformStart(seed) from the run contract
    run.seed = spec.seed;
    const double cpu0 = ThreadCpuSeconds();
    r = optimizer->Run(objective, run);
    objective.CloseTrace();
    facts.cpu_s = ThreadCpuSeconds() - cpu0;  // Result::cpu_s is the whole process's, other workers too
    facts.result = &r;
    // The fidelity the run ended at (the problem's, or its refinement after false targets), and,
    // outside the run's cost and time, whether the fast figure the optimizer saw can be trusted there.
    const auto& final_problem = static_cast<const SteeringProblem&>(objective.problem());
    facts.steps = final_problem.steps();
    facts.refinements = objective.refinements();
    if (!r.theta.empty()) facts.fast_error = final_problem.FastError(r.theta);
    out.trace_rows = TraceRows(spec.index, objective.trace());
  } catch (const std::exception& e) {  // the sweep goes on; the row says what happened
    facts.result = nullptr;
    facts.error = e.what();
    out.trace_rows.clear();
  }
  out.success = facts.result && r.success;
  out.error = !facts.result || r.status == Status::kBackendError || r.status == Status::kNumericalFailure;
  out.run_row = record.Row(facts);
  return out;
}

// The folder's three files.
struct SweepFiles {
  explicit SweepFiles(const fs::path& d)
      : dir(d),
        runs((d / "runs.csv").string()),
        trace((d / "trace.csv").string()),
        manifest((d / "manifest.json").string()) {}
  fs::path dir;
  std::string runs, trace, manifest;
};

// This invocation's runs: the shard's, of the chosen variants only.
std::vector<RunSpec> ShardRuns(const Suite& suite, const std::vector<RunSpec>& all, const RunnerOptions& o) {
  const std::set<std::string> labels(o.labels.begin(), o.labels.end());
  for (const std::string& l : labels)
    if (std::none_of(suite.variants.begin(), suite.variants.end(),
                     [&](const OptimizerVariant& v) { return v.label == l; }))
      throw std::invalid_argument("run: no optimizer variant labelled '" + l + "' in " + suite.path);
  std::vector<RunSpec> mine;
  for (const RunSpec& r : all)
    if (o.shard.Takes(r.index) && (labels.empty() || labels.count(suite.variants[r.variant].label))) mine.push_back(r);
  return mine;
}

// Resume: checks the folder's manifest against this sweep (or, without one, each row against the
// run list), keeps the complete rows of this shard's runs once each and the trace rows of those
// runs, and returns their indices. Without --resume an existing runs.csv is refused.
std::set<int> KeepFinishedRuns(const SweepFiles& files, const Suite& suite, const RunRecordColumns& record,
                               const std::vector<RunSpec>& all, const RunnerOptions& o, std::string* start_time) {
  std::set<int> done;
  const bool have_runs = fs::exists(files.runs);
  if (have_runs && !o.resume)
    throw std::invalid_argument(files.runs + " exists: pass --resume to continue that sweep, or choose another --out");
  if (!have_runs || !o.resume) return done;
  // Without manifest.json (a folder of a sweep killed in its first moments by an older version,
  // or a lost file) resume checks every row against the run list instead, and writes a new one.
  const bool have_manifest = fs::exists(files.manifest);
  if (!have_manifest && o.progress)
    std::cerr << "run: " << files.manifest
              << " is missing; keeping only the rows of runs.csv that match this suite's run list\n";
  if (have_manifest) {
    nlohmann::json m;
    try {
      m = nlohmann::json::parse(ReadFile(files.manifest));
    } catch (const std::exception& e) {
      throw std::invalid_argument(files.manifest + ": unreadable (" + std::string(e.what()) + ")");
    }
    CheckResumable(m, files.manifest, suite, o);
    *start_time = m.value("start_time", *start_time);
  }
  const std::string header = record.HeaderLine();
  if (FirstLine(files.runs) != header)
    throw std::invalid_argument("--resume: " + files.runs + " has a different header than this suite's");
  WriteSortedRows({files.runs}, header, files.runs, [&](const std::string& line, size_t) {
    const int idx = RunIndexOf(line);
    if (idx < 0 || idx >= static_cast<int>(all.size()) || !o.shard.Takes(idx) || done.count(idx)) return false;
    const std::vector<std::string> row = SplitCsvLine(line);
    if (row.size() != record.columns().size()) return false;
    if (!have_manifest && !record.Identifies(row, IdentityOf(suite, all[idx]))) return false;
    done.insert(idx);
    return true;
  });
  if (fs::exists(files.trace))
    WriteSortedRows({files.trace}, kTraceCsvHeader, files.trace, [&](const std::string& line, size_t) {
      return done.count(RunIndexOf(line)) && SplitCsvLine(line).size() == 6;
    });
  else
    WriteFileAtomic(files.trace, std::string(kTraceCsvHeader) + "\n");
  return done;
}

// The runs not yet done, on `jobs` worker threads; each finished run appends its trace, then its row.
void ExecuteRuns(const Suite& suite, const RunRecordColumns& record, const std::vector<RunSpec>& mine,
                 const std::set<int>& done, const SweepFiles& files, const RunnerOptions& o, SweepOutcome* outcome) {
  std::deque<RunSpec> parallel, serial;
  for (const RunSpec& r : mine)
    if (!done.count(r.index)) (suite.variants[r.variant].serial_only ? serial : parallel).push_back(r);
  const int pending = static_cast<int>(parallel.size() + serial.size());
  Scheduler scheduler(std::move(parallel), std::move(serial), o.stop);
  Progress progress(pending, o.progress);
  AppendFile runs_out(files.runs), trace_out(files.trace);
  std::mutex write_mu;
  std::string write_error;
  auto worker = [&] {
    RunSpec spec;
    bool is_serial = false;
    while (scheduler.Next(&spec, &is_serial)) {
      const RunRows rows = ExecuteRun(suite, record, spec);
      scheduler.Done(is_serial);
      std::lock_guard<std::mutex> lock(write_mu);
      try {
        trace_out.Write(rows.trace_rows);  // the trace first: a run is complete once its row is on disk
        runs_out.Write(rows.run_row);
      } catch (const std::exception& e) {
        write_error = e.what();
        return;
      }
      ++outcome->finished;
      outcome->unsuccessful += !rows.success;
      outcome->errors += rows.error;
      progress.Add(!rows.success, rows.error);
    }
  };
  const int jobs = std::max(1, std::min(o.jobs, std::max(1, pending)));
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (!write_error.empty()) throw std::runtime_error(write_error);
  outcome->interrupted = o.stop && o.stop->load() && outcome->finished < pending;
  if (outcome->interrupted) progress.Interrupted();
}

}  // namespace

SweepOutcome RunSweep(const Suite& suite, const RunnerOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const SweepFiles files(options.out_dir);
  const RunRecordColumns record = RecordColumnsOf(suite);
  const std::vector<RunSpec> all = MakeRunList(suite);
  const std::vector<RunSpec> mine = ShardRuns(suite, all, options);
  SweepOutcome outcome;
  outcome.shard_runs = static_cast<int>(mine.size());

  fs::create_directories(files.dir);
  const FolderLock lock(files.dir);  // before anything is read or written: one sweep per folder
  std::string start_time = Now();
  const std::set<int> done = KeepFinishedRuns(files, suite, record, all, options, &start_time);
  outcome.already_done = static_cast<int>(done.size());

  // The manifest first: a folder killed at any later moment names its suite, so --resume accepts it.
  nlohmann::json manifest = Manifest(suite, options, start_time, static_cast<int>(all.size()));
  manifest["runs"]["shard"] = mine.size();
  WriteFileAtomic(files.manifest, manifest.dump(2) + "\n");
  if (!fs::exists(files.runs) || !options.resume) {
    WriteFileAtomic(files.runs, record.HeaderLine() + "\n");
    WriteFileAtomic(files.trace, std::string(kTraceCsvHeader) + "\n");
  }

  ExecuteRuns(suite, record, mine, done, files, options, &outcome);

  // Run-list order, whatever order the workers finished in (an external sort: memory stays flat).
  WriteSortedRows({files.runs}, record.HeaderLine(), files.runs);
  WriteSortedRows({files.trace}, kTraceCsvHeader, files.trace);
  outcome.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  manifest["end_time"] = Now();
  manifest["interrupted"] = outcome.interrupted;
  manifest["runs"]["completed"] = outcome.already_done + outcome.finished;
  manifest["runs"]["this_invocation"] = outcome.finished;
  manifest["sweep_wall_s"] = outcome.wall_s;
  WriteFileAtomic(files.manifest, manifest.dump(2) + "\n");
  return outcome;
}

}  // namespace pendubench
