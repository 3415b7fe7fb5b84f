#include "experiments/suite/runner.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "core/format.h"
#include "core/objective.h"
#include "core/problem.h"
#include "experiments/analysis/anatomy.h"
#include "experiments/cli/build_info.h"
#include "experiments/io/files.h"
#include "experiments/suite/instances.h"
#include "experiments/suite/sorted_rows.h"
#include "optimizers/optimizer.h"

namespace pendubench {

const char* const kTraceCsvHeader = "run,rollouts,derivative_rollouts,cost,ft,wall_s";

namespace {

namespace fs = std::filesystem;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// Appends whole rows with one write() each, so a kill leaves at most one truncated last line.
class AppendFile {
 public:
  explicit AppendFile(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot open " + path + " for appending");
  }
  ~AppendFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  void Write(const std::string& s) {
    size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::write(fd_, s.data() + off, s.size() - off);
      if (n < 0) throw std::runtime_error("cannot write " + path_);
      off += static_cast<size_t>(n);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
};

// The complete lines of a CSV file (ending in '\n'); the header first.
std::vector<std::string> CompleteLines(const std::string& path) {
  const std::string text = ReadFile(path);
  std::vector<std::string> lines;
  size_t pos = 0;
  while (true) {
    const size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // a truncated last line is dropped
    lines.push_back(text.substr(pos, nl - pos));
    pos = nl + 1;
  }
  return lines;
}

// The first complete line of a file (its header), empty if it has none.
std::string FirstLine(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  if (!std::getline(in, line) || in.eof()) return "";  // no line, or one without its '\n'
  return line;
}

std::string OneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

bool IsError(const std::string& status) { return status == "backend_error" || status == "numerical_failure"; }

// Progress on stderr: a redrawn bar on a terminal, a plain line every 10% or 10 s otherwise.
class Progress {
 public:
  Progress(int total, bool enabled) : total_(total), enabled_(enabled), tty_(::isatty(2)) {}
  void Add(bool unsuccessful, bool error) {
    ++done_;
    unsuccessful_ += unsuccessful;
    errors_ += error;
    if (!enabled_ || total_ == 0) return;
    const double t = Elapsed();
    if (tty_) {
      if (t - last_ < 0.1 && done_ < total_) return;
      last_ = t;
      const int width = 30, fill = width * done_ / total_;
      std::string bar(fill, '=');
      bar.resize(width, ' ');
      std::fprintf(stderr, "\r[%s] %d/%d  unsuccessful %d  errors %d  %s\x1b[K", bar.c_str(), done_, total_,
                   unsuccessful_, errors_, Eta(t).c_str());
      if (done_ == total_) std::fprintf(stderr, "\n");
    } else {
      const int bucket = 10 * done_ / total_;
      if (bucket == bucket_ && t - last_ < 10 && done_ < total_) return;
      bucket_ = bucket;
      last_ = t;
      std::fprintf(stderr, "progress %d/%d runs  unsuccessful %d  errors %d  elapsed %.0f s  %s\n", done_, total_,
                   unsuccessful_, errors_, t, Eta(t).c_str());
    }
    std::fflush(stderr);
  }
  void Interrupted() {
    if (enabled_)
      std::fprintf(stderr, "%sinterrupted: finishing the running runs, starting no new ones\n", tty_ ? "\n" : "");
  }

 private:
  double Elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  std::string Eta(double t) const {
    if (done_ == 0) return "ETA ?";
    char buf[64];
    std::snprintf(buf, sizeof buf, "ETA %.0f s", t / done_ * (total_ - done_));
    return buf;
  }
  int total_, done_ = 0, unsuccessful_ = 0, errors_ = 0;
  bool enabled_, tty_;
  int bucket_ = 0;
  double last_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// CPU time of the calling thread: a run is single-threaded on its worker.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct RunRows {
  std::string run_row;
  std::string trace_rows;
  bool success = false, error = false;
};

// The columns an n-link suite adds after phi1..phiD: err_qJ and dqJ for joints 3..n of the widest
// chain, then every parameter name of the multi-series layouts (A1_1, phi3_2, ...), first seen first.
// Empty for two-link suites, whose runs.csv stays as it was.
std::vector<std::string> ChainColumns(const Suite& suite) {
  int links = 2;
  std::vector<std::string> names;
  for (const SuiteInstance& s : suite.instances) {
    const Case& c = s.problem_case;
    links = std::max(links, c.links());
    if (c.layout.num_series() > 1)
      for (const ParameterSpec& p : c.layout.parameters())
        if (p.name != "w" && std::find(names.begin(), names.end(), p.name) == names.end()) names.push_back(p.name);
  }
  std::vector<std::string> cols;
  for (int j = 3; j <= links; ++j) cols.push_back("err_q" + std::to_string(j));
  for (int j = 3; j <= links; ++j) cols.push_back("dq" + std::to_string(j));
  cols.insert(cols.end(), names.begin(), names.end());
  return cols;
}

RunRows ExecuteRun(const Suite& suite, const RunSpec& spec, int max_harmonics) {
  const SuiteInstance& inst = suite.instances[spec.instance];
  const OptimizerVariant& var = suite.variants[spec.variant];
  const Case& c = inst.problem_case;
  std::vector<std::string> f = {std::to_string(spec.index),
                                suite.name,
                                inst.group,
                                inst.family,
                                std::to_string(inst.instance),
                                var.label,
                                var.optimizer,
                                std::to_string(spec.repetition),
                                std::to_string(spec.seed),
                                std::to_string(c.layout.num_free()),
                                FormatNumber(c.eps0)};
  RunRows out;
  std::string status, message, fast_error;
  std::vector<std::string> values;  // from ft to backend_code, filled on a normal finish
  double wall_s = 0, cpu_s = 0;
  try {
    const SteeringProblem problem(c);
    const std::unique_ptr<Optimizer> optimizer = MakeOptimizer(var.optimizer, var.options);
    Objective objective(problem, Budget{suite.max_cost, suite.max_wall_s, c.eps0}, nullptr);
    RunContext run;  // a method that takes a start gets DrawUniformStart(seed) from the run contract
    run.seed = spec.seed;
    const double cpu0 = ThreadCpuSeconds();
    const Result r = optimizer->Run(objective, run);
    objective.CloseTrace();
    const double run_cpu_s = ThreadCpuSeconds() - cpu0;
    status = ToString(r.status);
    message = r.message;
    wall_s = r.wall_s;
    cpu_s = run_cpu_s;  // Result::cpu_s is the whole process's, which counts the other workers too
    out.success = r.success;
    const bool have = !r.theta.empty();
    const TerminalReport& v = r.verified;
    auto joint = [&](const std::vector<double>& per_joint, size_t j) {
      return have && j < per_joint.size() ? FormatNumber(per_joint[j]) : std::string();
    };
    values = {r.success ? "1" : "0",
              have ? FormatNumber(r.ft) : "",
              have ? FormatNumber(v.ft) : "",
              joint(v.err_q, 0),
              joint(v.err_q, 1),
              joint(v.dq, 0),
              joint(v.dq, 1),
              have ? FormatNumber(v.tf_s) : ""};
    const std::vector<double> full = have ? c.layout.FullValues(r.theta) : std::vector<double>();
    const int d = c.layout.harmonics();
    auto at = [&](int j) { return have ? FormatNumber(full[j]) : std::string(); };
    values.push_back(at(0));
    const bool one_series = c.layout.num_series() == 1;  // else the named columns below
    for (int i = 0; i < max_harmonics; ++i) values.push_back(one_series && i < d ? at(1 + i) : "");
    for (int i = 0; i < max_harmonics; ++i) values.push_back(one_series && i < d ? at(1 + d + i) : "");
    for (const std::string& col : ChainColumns(suite)) {
      std::string cell;
      const bool joint_err = col.rfind("err_q", 0) == 0, joint_dq = col.rfind("dq", 0) == 0;
      if (have && (joint_err || joint_dq)) {
        const size_t j = std::stoul(col.substr(joint_err ? 5 : 2)) - 1;
        const std::vector<double>& v_j = joint_err ? v.err_q : v.dq;
        if (j < v_j.size()) cell = FormatNumber(v_j[j]);
      } else if (have && !one_series) {
        const auto& ps = c.layout.parameters();
        for (size_t k = 0; k < ps.size(); ++k)
          if (ps[k].name == col) cell = at(static_cast<int>(k));
      }
      values.push_back(cell);
    }
    values.insert(
        values.end(),
        {std::to_string(r.rollouts), std::to_string(r.derivative_rollouts), std::to_string(r.cost),
         have ? FormatNumber(v.peak_torque_nm) : "", have ? FormatNumber(v.effort) : "", std::to_string(r.backend_code),
         have && !std::isnan(v.ft_check) ? FormatNumber(v.ft_check) : "", r.marginal ? "1" : "0",
         EndedAt(c.layout, r.theta, r.success || r.marginal, IsError(ToString(r.status)))});
    // Outside the run's cost and time: whether the fast figure the optimizer saw can be trusted there.
    if (have) fast_error = FormatNumber(problem.FastError(r.theta));
    for (const TracePoint& p : objective.trace())
      out.trace_rows += std::to_string(spec.index) + "," + std::to_string(p.rollouts) + "," +
                        std::to_string(p.derivative_rollouts) + "," + std::to_string(p.cost) + "," +
                        FormatNumber(p.ft) + "," + FormatNumber(p.wall_s) + "\n";
  } catch (const std::exception& e) {  // the sweep goes on; the row says what happened
    status = "backend_error";
    message = std::string("exception: ") + e.what();
    // The cells from success to ended_at, sized and named by the header: after the leading fields
    // and status; message, fast_error, wall_s and cpu_s follow.
    const std::vector<std::string> header = RunsCsvHeader(suite);
    const size_t first = f.size() + 1;
    values.assign(header.size() - first - 4, "");
    auto cell = [&](const char* name) -> std::string& {
      return values[static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin()) - first];
    };
    cell("success") = "0";
    cell("marginal") = "0";
    cell("ended_at") = "error";
    out.trace_rows.clear();
  }
  out.error = IsError(status);
  f.push_back(status);
  f.insert(f.end(), values.begin(), values.end());
  f.push_back(CsvField(OneLine(message)));
  f.push_back(fast_error);
  f.push_back(FormatNumber(wall_s));
  f.push_back(FormatNumber(cpu_s));
  out.run_row = Join(f, ",") + "\n";
  return out;
}

int MaxHarmonics(const Suite& suite) {
  int d = 1;
  for (const SuiteInstance& s : suite.instances) d = std::max(d, s.problem_case.layout.harmonics());
  return d;
}

nlohmann::json VariantsJson(const Suite& suite) {
  nlohmann::json variants = nlohmann::json::array();
  for (const OptimizerVariant& v : suite.variants)
    variants.push_back({{"label", v.label},
                        {"optimizer", v.optimizer},
                        {"options", v.options},
                        {"seed_independent", v.seed_independent},
                        {"repetitions", v.seed_independent ? 1 : suite.repetitions}});
  return variants;
}

// How the instances a manifest records differ from the suite's ("" when their names and hashes
// agree), for a message.
std::string InstancesDiffer(const nlohmann::json& recorded, const Suite& suite) {
  if (!recorded.is_array() || recorded.size() != suite.instances.size())
    return "records " + std::to_string(recorded.is_array() ? recorded.size() : 0) + " instances, the suite now has " +
           std::to_string(suite.instances.size());
  for (size_t i = 0; i < suite.instances.size(); ++i) {
    const Case& c = suite.instances[i].problem_case;
    if (!recorded[i].is_object() || recorded[i].value("name", std::string()) != c.name ||
        recorded[i].value("sha256", std::string()) != ResolvedSha256(c))
      return "records instance " + std::to_string(i + 1) + " (" + c.name +
             ") with other resolved start, target or model than the suite now gives it";
  }
  return "";
}

// What built this binary; --resume compares it with the manifest's.
nlohmann::json BuildJson() {
  const BuildInfo& b = GetBuildInfo();
  return {{"version", b.version},     {"compiler", b.compiler},
          {"flags", b.flags},         {"build_type", b.build_type},
          {"libraries", b.libraries}, {"git_commit", b.git_commit},
          {"git_dirty", b.git_dirty}, {"git_diff_sha256", b.git_diff_sha256}};
}

nlohmann::json Manifest(const Suite& suite, const RunnerOptions& o, const std::string& start, int total_runs) {
  nlohmann::json m;
  const BuildInfo& b = GetBuildInfo();
  char host[256] = "";
  ::gethostname(host, sizeof host - 1);
  m["suite"] = {
      {"path", suite.path}, {"name", suite.name}, {"sha256", suite.sha256}, {"description", suite.description}};
  m["case_files"] = suite.case_files;
  m["git_commit"] = b.git_commit;  // of the binary that ran (embedded at build time)
  m["git_dirty"] = b.git_dirty;
  m["build"] = BuildJson();
  m["host"] = host;
  m["command"] = o.command_line;
  m["start_time"] = start;
  m["end_time"] = nullptr;
  m["shard"] = o.shard.ToString();
  m["jobs"] = o.jobs;
  m["budget"] = {{"max_cost", suite.max_cost}, {"max_wall_s", suite.max_wall_s}};
  m["targets"] = suite.targets;
  m["bootstrap"] = suite.bootstrap;
  m["repetitions"] = suite.repetitions;
  m["instances"] = suite.instances.size();
  m["resolved_instances"] = InstancesJson(suite);  // every instance's start, target and model, hashed
  m["variants"] = VariantsJson(suite);
  if (!o.labels.empty()) m["labels"] = o.labels;
  m["runs"] = {{"suite_total", total_runs}};
  return m;
}

// The scheduler: parallel runs to anyone; serial-only runs one at a time.
class Scheduler {
 public:
  Scheduler(std::deque<RunSpec> parallel, std::deque<RunSpec> serial, const std::atomic<bool>* stop)
      : parallel_(std::move(parallel)), serial_(std::move(serial)), stop_(stop) {}
  // False when nothing is left (or a stop was requested).
  bool Next(RunSpec* spec, bool* serial) {
    std::unique_lock<std::mutex> lock(mu_);
    while (true) {
      if (stop_ && stop_->load()) return false;
      if (!serial_.empty() && !serial_running_) {
        *spec = serial_.front();
        serial_.pop_front();
        serial_running_ = true;
        *serial = true;
        return true;
      }
      if (!parallel_.empty()) {
        *spec = parallel_.front();
        parallel_.pop_front();
        *serial = false;
        return true;
      }
      if (serial_.empty()) return false;
      cv_.wait_for(lock, std::chrono::milliseconds(200));  // a serial run is going; poll the stop flag
    }
  }
  void Done(bool serial) {
    std::lock_guard<std::mutex> lock(mu_);
    if (serial) serial_running_ = false;
    cv_.notify_all();
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<RunSpec> parallel_, serial_;
  bool serial_running_ = false;
  const std::atomic<bool>* stop_;
};

// The run folder's lock: an flock on OUT/run.lock, held for the whole sweep. The kernel drops it
// when the holder exits in any way (kill -9 included), so a lock file left behind is stale by
// definition and the next run takes it over; a live holder makes a second run or --resume refuse.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir) {
    const std::string path = (dir / "run.lock").string();
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot open " + path);
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      char buf[128] = {};
      const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
      std::string holder = n > 0 ? std::string(buf, n) : std::string("another process");
      while (!holder.empty() && holder.back() == '\n') holder.pop_back();
      ::close(fd_);
      throw std::invalid_argument(dir.string() + ": in use by a running sweep (" + holder +
                                  "); wait for it to end or choose another --out");
    }
    const std::string me = "pid " + std::to_string(::getpid()) + ", started " + Now() + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size()))
      throw std::runtime_error("cannot write " + path);
  }
  ~FolderLock() { ::close(fd_); }  // closing releases the flock
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// Whether a runs.csv row is run `spec` of this suite: its suite, case, label, repetition and seed
// columns agree with the run list (how resume checks rows when manifest.json is missing).
bool RowMatches(const std::vector<std::string>& row, const Suite& suite, const RunSpec& spec) {
  const SuiteInstance& inst = suite.instances[spec.instance];
  return row.size() > 8 && row[1] == suite.name && row[3] == inst.family && row[4] == std::to_string(inst.instance) &&
         row[5] == suite.variants[spec.variant].label && row[7] == std::to_string(spec.repetition) &&
         row[8] == std::to_string(spec.seed);
}

}  // namespace

uint64_t RunSeed(const std::string& suite, const std::string& case_name, int instance, const std::string& label,
                 int repetition) {
  return HashStrings({suite, case_name, std::to_string(instance), label, std::to_string(repetition)});
}

std::vector<RunSpec> MakeRunList(const Suite& suite) {
  std::vector<RunSpec> runs;
  const size_t file_variants = std::min<size_t>(std::max(0, suite.file_variants), suite.variants.size());
  for (auto [first, last] : {std::pair<size_t, size_t>{0, file_variants}, {file_variants, suite.variants.size()}})
    for (size_t i = 0; i < suite.instances.size(); ++i)
      for (size_t v = first; v < last; ++v)
        for (int r = 0; r < (suite.variants[v].seed_independent ? 1 : suite.repetitions); ++r) {
          RunSpec s;
          s.index = static_cast<int>(runs.size());
          s.instance = static_cast<int>(i);
          s.variant = static_cast<int>(v);
          s.repetition = r;
          s.seed =
              RunSeed(suite.name, suite.instances[i].family, suite.instances[i].instance, suite.variants[v].label, r);
          runs.push_back(s);
        }
  return runs;
}

Shard ParseShard(const std::string& text) {
  Shard s;
  int k = 0, n = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &k, &n, &extra) != 2 || n < 1 || k < 1 || k > n)
    throw std::invalid_argument("--shard '" + text + "': expected K/N with 1 <= K <= N (e.g. 3/10)");
  s.k = k;
  s.n = n;
  return s;
}

std::vector<std::string> RunsCsvHeader(const Suite& suite) {
  std::vector<std::string> h = {"run",         "suite",  "group",     "case", "instance", "label",   "optimizer",
                                "repetition",  "seed",   "dimension", "eps0", "status",   "success", "ft",
                                "verified_ft", "err_q1", "err_q2",    "dq1",  "dq2",      "tf_s",    "w"};
  const int d = MaxHarmonics(suite);
  for (int i = 1; i <= d; ++i) h.push_back("A" + std::to_string(i));
  for (int i = 1; i <= d; ++i) h.push_back("phi" + std::to_string(i));
  for (const std::string& c : ChainColumns(suite)) h.push_back(c);
  for (const char* c : {"rollouts", "derivative_rollouts", "cost", "peak_torque_nm", "effort", "backend_code",
                        "verified_ft_check", "marginal", "ended_at", "message", "fast_error", "wall_s", "cpu_s"})
    h.push_back(c);
  return h;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos && !s.empty() && s.front() != ' ') return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        cur += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        cur += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

int CsvTable::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

CsvTable ReadCsv(const std::string& path) {
  CsvTable t;
  const std::vector<std::string> lines = CompleteLines(path);
  if (lines.empty()) throw std::runtime_error(path + ": empty file (no header)");
  t.header = SplitCsvLine(lines[0]);
  for (size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    auto row = SplitCsvLine(lines[i]);
    if (row.size() != t.header.size())
      throw std::runtime_error(path + ":" + std::to_string(i + 1) + ": " + std::to_string(row.size()) +
                               " fields, the header has " + std::to_string(t.header.size()));
    t.rows.push_back(std::move(row));
  }
  return t;
}

SweepOutcome RunSweep(const Suite& suite, const RunnerOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path dir(options.out_dir);
  const std::string runs_path = (dir / "runs.csv").string(), trace_path = (dir / "trace.csv").string(),
                    manifest_path = (dir / "manifest.json").string();
  const std::string header = Join(RunsCsvHeader(suite), ",");
  const std::vector<RunSpec> all = MakeRunList(suite);
  std::set<std::string> labels(options.labels.begin(), options.labels.end());
  for (const std::string& l : labels)
    if (std::none_of(suite.variants.begin(), suite.variants.end(),
                     [&](const OptimizerVariant& v) { return v.label == l; }))
      throw std::invalid_argument("run: no optimizer variant labelled '" + l + "' in " + suite.path);
  std::vector<RunSpec> mine;
  for (const RunSpec& r : all)
    if (options.shard.Takes(r.index) && (labels.empty() || labels.count(suite.variants[r.variant].label)))
      mine.push_back(r);

  SweepOutcome outcome;
  outcome.shard_runs = static_cast<int>(mine.size());
  std::set<int> done;
  std::string start_time = Now();
  fs::create_directories(dir);
  const FolderLock lock(dir);  // before anything is read or written: one sweep per folder
  const bool have_runs = fs::exists(runs_path);
  if (have_runs && !options.resume)
    throw std::invalid_argument(runs_path + " exists: pass --resume to continue that sweep, or choose another --out");
  // Without manifest.json (a folder of a sweep killed in its first moments by an older version,
  // or a lost file) resume checks every row against the run list instead, and writes a new one.
  const bool have_manifest = fs::exists(manifest_path);
  if (options.resume && have_runs && !have_manifest && options.progress)
    std::cerr << "run: " << manifest_path
              << " is missing; keeping only the rows of runs.csv that match this suite's run list\n";
  if (options.resume && have_runs && have_manifest) {
    nlohmann::json m;
    try {
      m = nlohmann::json::parse(ReadFile(manifest_path));
    } catch (const std::exception& e) {
      throw std::invalid_argument(manifest_path + ": unreadable (" + std::string(e.what()) + ")");
    }
    const std::string hash = m.value("/suite/sha256"_json_pointer, std::string());
    if (hash != suite.sha256)
      throw std::invalid_argument("--resume: " + manifest_path + " was written for a suite file with SHA-256 " + hash +
                                  ", but " + suite.path + " now has " + suite.sha256 +
                                  "; the suite changed, so run it into a new --out folder");
    if (m.contains("case_files") && m["case_files"] != nlohmann::json(suite.case_files))
      throw std::invalid_argument("--resume: a case file of the suite changed since " + manifest_path +
                                  " was written (see its case_files hashes); run the suite into a new --out folder");
    if (m.contains("variants") && m["variants"] != VariantsJson(suite))
      throw std::invalid_argument("--resume: " + manifest_path +
                                  " lists other optimizer variants than this run; "
                                  "run it into a new --out folder");
    // A manifest from before resolved_instances was recorded has no such key: the suite, case file
    // and build checks pin its instances.
    if (m.contains("resolved_instances")) {
      const std::string differ = InstancesDiffer(m["resolved_instances"], suite);
      if (!differ.empty())
        throw std::invalid_argument("--resume: " + manifest_path + " " + differ +
                                    " (see its resolved_instances); run the suite into a new --out folder");
    }
    if (m.value("build", nlohmann::json()) != BuildJson())
      throw std::invalid_argument("--resume: " + manifest_path + " was written by another build (git " +
                                  m.value("/build/git_commit"_json_pointer, std::string("?")) +
                                  ") than this binary (git " + GetBuildInfo().git_commit +
                                  (GetBuildInfo().git_dirty ? ", modified" : "") +
                                  "); finish it with that build, or run the suite into a new --out folder");
    if (m.value("shard", std::string()) != options.shard.ToString())
      throw std::invalid_argument("--resume: " + manifest_path + " is for shard " + m.value("shard", std::string()) +
                                  ", not " + options.shard.ToString());
    start_time = m.value("start_time", start_time);
  }
  if (options.resume && have_runs) {
    // Keep the complete rows of this shard's runs, once each; rewrite without a truncated tail.
    if (FirstLine(runs_path) != header)
      throw std::invalid_argument("--resume: " + runs_path + " has a different header than this suite's");
    const size_t fields = RunsCsvHeader(suite).size();
    WriteSortedRows({runs_path}, header, runs_path, [&](const std::string& line, size_t) {
      const int idx = RunIndexOf(line);
      if (idx < 0 || idx >= static_cast<int>(all.size()) || !options.shard.Takes(idx)) return false;
      const std::vector<std::string> row = SplitCsvLine(line);
      if (row.size() != fields || done.count(idx)) return false;
      if (!have_manifest && !RowMatches(row, suite, all[idx])) return false;
      done.insert(idx);
      return true;
    });
    if (fs::exists(trace_path))
      WriteSortedRows({trace_path}, kTraceCsvHeader, trace_path, [&](const std::string& line, size_t) {
        return done.count(RunIndexOf(line)) && SplitCsvLine(line).size() == 6;
      });
    else
      WriteFileAtomic(trace_path, std::string(kTraceCsvHeader) + "\n");
  }
  outcome.already_done = static_cast<int>(done.size());
  // The manifest first: a folder killed at any later moment names its suite, so --resume accepts it.
  nlohmann::json manifest = Manifest(suite, options, start_time, static_cast<int>(all.size()));
  manifest["runs"]["shard"] = mine.size();
  WriteFileAtomic(manifest_path, manifest.dump(2) + "\n");
  if (!(options.resume && have_runs)) {
    WriteFileAtomic(runs_path, header + "\n");
    WriteFileAtomic(trace_path, std::string(kTraceCsvHeader) + "\n");
  }

  std::deque<RunSpec> parallel, serial;
  for (const RunSpec& r : mine)
    if (!done.count(r.index)) (suite.variants[r.variant].serial_only ? serial : parallel).push_back(r);
  const int pending = static_cast<int>(parallel.size() + serial.size());
  Scheduler scheduler(std::move(parallel), std::move(serial), options.stop);
  Progress progress(pending, options.progress);
  AppendFile runs_out(runs_path), trace_out(trace_path);
  std::mutex write_mu;
  std::string write_error;
  const int max_harmonics = MaxHarmonics(suite);

  auto worker = [&] {
    RunSpec spec;
    bool is_serial = false;
    while (scheduler.Next(&spec, &is_serial)) {
      const RunRows rows = ExecuteRun(suite, spec, max_harmonics);
      scheduler.Done(is_serial);
      std::lock_guard<std::mutex> lock(write_mu);
      try {
        trace_out.Write(rows.trace_rows);  // the trace first: a run is complete once its row is on disk
        runs_out.Write(rows.run_row);
      } catch (const std::exception& e) {
        write_error = e.what();
        return;
      }
      ++outcome.finished;
      outcome.unsuccessful += !rows.success;
      outcome.errors += rows.error;
      progress.Add(!rows.success, rows.error);
    }
  };
  const int jobs = std::max(1, std::min(options.jobs, std::max(1, pending)));
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (!write_error.empty()) throw std::runtime_error(write_error);
  outcome.interrupted = options.stop && options.stop->load() && outcome.finished < pending;
  if (outcome.interrupted) progress.Interrupted();

  // Run-list order, whatever order the workers finished in (an external sort: memory stays flat).
  WriteSortedRows({runs_path}, header, runs_path);
  WriteSortedRows({trace_path}, kTraceCsvHeader, trace_path);
  outcome.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  manifest["end_time"] = Now();
  manifest["interrupted"] = outcome.interrupted;
  manifest["runs"]["completed"] = outcome.already_done + outcome.finished;
  manifest["runs"]["this_invocation"] = outcome.finished;
  manifest["sweep_wall_s"] = outcome.wall_s;
  WriteFileAtomic(manifest_path, manifest.dump(2) + "\n");
  return outcome;
}

void MergeRuns(const std::vector<std::string>& dirs, const std::string& out_dir) {
  if (dirs.empty()) throw std::invalid_argument("merge: give at least one folder");
  const fs::path out(out_dir);
  if (fs::exists(out / "runs.csv"))
    throw std::invalid_argument("merge: " + (out / "runs.csv").string() + " exists; choose an empty --out folder");
  nlohmann::json first;
  std::string header;
  std::vector<std::string> runs_files, trace_files;
  std::map<int, size_t> seen;  // run index -> the folder it came from
  std::vector<std::string> shards;
  long completed = 0;
  for (const std::string& d : dirs) {
    const fs::path p(d);
    nlohmann::json m;
    try {
      m = nlohmann::json::parse(ReadFile((p / "manifest.json").string()));
    } catch (const std::exception& e) {
      throw std::invalid_argument("merge: " + (p / "manifest.json").string() + ": " + e.what());
    }
    const std::string hash = m.value("/suite/sha256"_json_pointer, std::string());
    if (first.is_null()) {
      first = m;
    } else if (hash != first.value("/suite/sha256"_json_pointer, std::string())) {
      throw std::invalid_argument("merge: " + d + " ran a different suite file (SHA-256 " + hash + ") than " + dirs[0]);
    } else if (m.contains("resolved_instances") && first.contains("resolved_instances") &&
               m["resolved_instances"] != first["resolved_instances"]) {
      throw std::invalid_argument("merge: " + d + " resolved the suite's instances to other numbers than " + dirs[0] +
                                  " (see their manifests' resolved_instances)");
    } else {  // another folder of the same suite file may have run added variants (the Python runner's)
      for (const auto& v : m.value("variants", nlohmann::json::array()))
        if (std::find(first["variants"].begin(), first["variants"].end(), v) == first["variants"].end())
          first["variants"].push_back(v);
      first["runs"]["suite_total"] =
          std::max(first.value("/runs/suite_total"_json_pointer, 0L), m.value("/runs/suite_total"_json_pointer, 0L));
    }
    shards.push_back(m.value("shard", std::string("?")));
    // Checked here, row by row, before anything is written; the rows are sorted below.
    const std::string runs_file = (p / "runs.csv").string(), trace_file = (p / "trace.csv").string();
    const std::string first_line = FirstLine(runs_file);
    if (first_line.empty()) throw std::invalid_argument("merge: " + d + "/runs.csv: empty");
    if (header.empty()) header = first_line;
    if (first_line != header) throw std::invalid_argument("merge: " + d + "/runs.csv: header differs from " + dirs[0]);
    bool first = true;
    ForEachCompleteLine(runs_file, [&](const std::string& line) {
      if (std::exchange(first, false)) return;
      const int idx = RunIndexOf(line);
      if (const auto [at, fresh] = seen.emplace(idx, runs_files.size()); !fresh)
        throw std::invalid_argument("merge: run " + std::to_string(idx) + " appears in both " + dirs[at->second] +
                                    " and " + d);
      ++completed;
    });
    if (!fs::exists(trace_file)) throw std::runtime_error("cannot read " + trace_file);
    runs_files.push_back(runs_file);
    trace_files.push_back(trace_file);
  }
  fs::create_directories(out);
  WriteSortedRows(runs_files, header, (out / "runs.csv").string());
  WriteSortedRows(trace_files, kTraceCsvHeader, (out / "trace.csv").string());
  first["shard"] = "merged";
  first["merged_from"] = dirs;
  first["merged_shards"] = shards;
  first["runs"]["completed"] = completed;
  first["runs"].erase("shard");
  first["runs"].erase("this_invocation");
  first.erase("labels");
  const long total = first.value("/runs/suite_total"_json_pointer, 0L);
  if (completed < total)
    std::cerr << "merge: " << completed << " of " << total << " runs present (" << total - completed << " missing)\n";
  WriteFileAtomic((out / "manifest.json").string(), first.dump(2) + "\n");
}

}  // namespace pendubench
