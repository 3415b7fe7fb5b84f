// The runner end to end, through the CLI binary where the process matters (exit codes, kill -9,
// SIGINT) and in-process where a test optimizer is needed (exceptions, serial-only scheduling).
#include "experiments/suite/runner.h"
#include "experiments/record/csv.h"
#include "experiments/suite/merge.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "experiments/analysis/report.h"
#include "experiments/suite/instances.h"
#include "experiments/suite/suite.h"
#include "optimizers/optimizer.h"
#include "tests/temp_dir.h"

extern char** environ;

namespace pendubench {
namespace {

namespace fs = std::filesystem;

const std::string kSmoke = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/suites/smoke.toml";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The file without its timing columns (the last `timing` fields of every line).
std::string WithoutTiming(const fs::path& p, int timing) {
  std::istringstream in(Slurp(p));
  std::string line, out;
  while (std::getline(in, line)) {
    for (int k = 0; k < timing; ++k) line = line.substr(0, line.rfind(','));
    out += line + "\n";
  }
  return out;
}

using testing::TempDir;

pid_t Spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all = {PENDUBENCH_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int Cli(const std::vector<std::string>& args, const fs::path& log) { return Wait(Spawn(args, log)); }

int Lines(const fs::path& p) {
  const std::string s = Slurp(p);
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// One unsharded run of the smoke suite with 2 jobs, shared by the tests below. ctest runs each test
// in its own process, so the run is cached in the build tree, keyed by the suite, its case files and
// the binary (size and modification time); a new build or an edited input makes a new one.
class SmokeRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path binary(PENDUBENCH_BINARY);
    const auto stamp = fs::last_write_time(binary).time_since_epoch().count();
    const std::string cases = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/";
    const std::string key =
        std::to_string(HashStrings({Slurp(kSmoke), Slurp(cases + "case_a.toml"), Slurp(cases + "case_b.toml"),
                                    std::to_string(fs::file_size(binary)), std::to_string(stamp)}));
    full_ = binary.parent_path() / "test_cache" / ("smoke_full_" + key);
    if (fs::exists(full_ / "manifest.json") &&
        Slurp(full_ / "manifest.json").find("\"end_time\": \"") != std::string::npos)
      return;
    dir_ = new TempDir;
    ASSERT_EQ(Cli({"run", kSmoke, "--jobs", "2", "--out", (*dir_ / "full").string()}, *dir_ / "full.log"), 0)
        << Slurp(*dir_ / "full.log");
    fs::create_directories(full_.parent_path());
    std::error_code ec;
    fs::rename(*dir_ / "full", full_, ec);  // another test process may have won the race: use its copy
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Full() { return full_; }
  static void ExpectSameAsFull(const fs::path& d) {
    EXPECT_EQ(WithoutTiming(d / "runs.csv", 2), WithoutTiming(Full() / "runs.csv", 2));
    EXPECT_EQ(WithoutTiming(d / "trace.csv", 1), WithoutTiming(Full() / "trace.csv", 1));
  }
  static inline TempDir* dir_ = nullptr;
  static inline fs::path full_;
};

TEST_F(SmokeRun, EveryRunHasOneCompleteRowInRunOrder) {
  const CsvTable t = ReadCsv((Full() / "runs.csv").string());
  ASSERT_EQ(t.rows.size(), 16u);
  for (size_t i = 0; i < t.rows.size(); ++i) EXPECT_EQ(t.rows[i][0], std::to_string(i));
  EXPECT_EQ(t.header[t.header.size() - 2], "wall_s");
  const int status = t.Column("status"), w = t.Column("w"), seed = t.Column("seed");
  for (const auto& r : t.rows) {
    EXPECT_FALSE(r[w].empty());
    EXPECT_NE(r[status], "backend_error");
  }
  EXPECT_EQ(t.rows[0][seed], std::to_string(RunSeed("smoke", "case_a", 0, "pso", 0)));
  const std::string manifest = Slurp(Full() / "manifest.json");
  EXPECT_NE(manifest.find("\"sha256\""), std::string::npos);
  EXPECT_NE(manifest.find("\"end_time\": \"20"), std::string::npos);
  EXPECT_NE(manifest.find("\"compiler\""), std::string::npos);
}

TEST_F(SmokeRun, ManifestRecordsEveryInstanceResolved) {
  const nlohmann::json m = nlohmann::json::parse(Slurp(Full() / "manifest.json"));
  const Suite suite = LoadSuite(kSmoke);
  EXPECT_EQ(m["instances"], suite.instances.size());  // the count, as before
  const nlohmann::json& list = m["resolved_instances"];
  ASSERT_EQ(list.size(), suite.instances.size());
  for (size_t i = 0; i < list.size(); ++i) {
    const Case& c = suite.instances[i].problem_case;
    EXPECT_EQ(list[i]["name"], c.name);
    EXPECT_EQ(list[i]["group"], suite.instances[i].group);
    EXPECT_EQ(list[i]["links"], c.links());
    EXPECT_EQ(list[i]["passive"].get<std::vector<int>>(), c.model.passive);
    EXPECT_EQ(list[i]["start_q"].get<std::vector<double>>(), c.start_q);
    EXPECT_EQ(list[i]["start_dq"].get<std::vector<double>>(), c.start_dq);
    EXPECT_EQ(list[i]["target_q"].get<std::vector<double>>(), c.target_q);
    for (int r = 0; r < c.links(); ++r)
      for (int k = 0; k < c.links(); ++k) EXPECT_EQ(list[i]["mu"][r][k].get<double>(), c.model.mu[r][k]);
    EXPECT_EQ(list[i]["length_m"][1].get<double>(), c.model.length_m[1]);
    EXPECT_EQ(list[i]["sha256"], ResolvedSha256(c));
  }
  EXPECT_EQ(list[3]["name"], "targets#2");
}

TEST_F(SmokeRun, OneJobGivesTheSameFilesAsTwo) {
  TempDir d;
  ASSERT_EQ(Cli({"run", kSmoke, "--jobs", "1", "--quiet", "--out", (d / "one").string()}, d / "log"), 0);
  ExpectSameAsFull(d / "one");
}

TEST_F(SmokeRun, ShardedThenMergedEqualsUnsharded) {
  TempDir d;
  ASSERT_EQ(Cli({"run", kSmoke, "--jobs", "2", "--quiet", "--shard", "1/2", "--out", (d / "s1").string()}, d / "l1"),
            0);
  ASSERT_EQ(Cli({"run", kSmoke, "--jobs", "2", "--quiet", "--shard", "2/2", "--out", (d / "s2").string()}, d / "l2"),
            0);
  EXPECT_EQ(Lines(d / "s1/runs.csv"), 9);  // header + 8
  ASSERT_EQ(Cli({"merge", (d / "s2").string(), (d / "s1").string(), "--out", (d / "m").string()}, d / "lm"), 0)
      << Slurp(d / "lm");
  ExpectSameAsFull(d / "m");
  const auto resolved = [](const fs::path& dir) {
    return nlohmann::json::parse(Slurp(dir / "manifest.json"))["resolved_instances"];
  };
  EXPECT_EQ(resolved(d / "m"), resolved(Full()));
  // Merging a shard twice is refused.
  EXPECT_EQ(Cli({"merge", (d / "s1").string(), (d / "s1").string(), "--out", (d / "m2").string()}, d / "lm2"), 2);
  EXPECT_NE(Slurp(d / "lm2").find("appears in both"), std::string::npos);
  // So is merging folders whose manifests resolved the instances differently.
  nlohmann::json m = nlohmann::json::parse(Slurp(d / "s2/manifest.json"));
  m["resolved_instances"][0]["target_q"][0] = 0.25;
  std::ofstream(d / "s2/manifest.json", std::ios::trunc) << m.dump(2);
  EXPECT_EQ(Cli({"merge", (d / "s1").string(), (d / "s2").string(), "--out", (d / "m3").string()}, d / "lm3"), 2);
  EXPECT_NE(Slurp(d / "lm3").find("resolved the suite's instances to other numbers"), std::string::npos)
      << Slurp(d / "lm3");
}

TEST_F(SmokeRun, ResumeAfterATruncatedRowAndLostRows) {
  TempDir d;
  fs::copy(Full(), d / "r");
  // Keep the header and rows 0-5, then half of row 6 (what a kill mid-write could leave).
  std::istringstream in(Slurp(Full() / "runs.csv"));
  std::string line, kept;
  for (int i = 0; i < 7 && std::getline(in, line); ++i) kept += line + "\n";
  std::getline(in, line);
  kept += line.substr(0, line.size() / 2);
  std::ofstream(d / "r/runs.csv", std::ios::trunc) << kept;
  ASSERT_EQ(Cli({"run", kSmoke, "--jobs", "2", "--quiet", "--resume", "--out", (d / "r").string()}, d / "log"), 0)
      << Slurp(d / "log");
  ExpectSameAsFull(d / "r");
  EXPECT_NE(Slurp(d / "log").find("10 runs finished"), std::string::npos) << Slurp(d / "log");
}

TEST_F(SmokeRun, ResumeAfterKillNine) {
  TempDir d;
  const fs::path out = d / "k";
  const pid_t pid = Spawn({"run", kSmoke, "--jobs", "1", "--out", out.string()}, d / "log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline && (!fs::exists(out / "runs.csv") || Lines(out / "runs.csv") < 4))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGKILL);
  Wait(pid);
  ASSERT_EQ(Cli({"run", kSmoke, "--jobs", "2", "--quiet", "--resume", "--out", out.string()}, d / "log2"), 0)
      << Slurp(d / "log2");
  ExpectSameAsFull(out);
}

// Killed at 20 moments spread (geometrically) over its first second, from before the folder
// exists to mid-sweep, every folder resumes to the same files as an uninterrupted run.
TEST_F(SmokeRun, KilledAtTwentyMomentsInItsFirstSecondEveryFolderResumes) {
  TempDir d;
  for (int k = 0; k < 20; ++k) {
    const auto moment = std::chrono::microseconds(static_cast<long>(1000 * std::pow(1000.0, k / 19.0)));
    const fs::path out = d / std::to_string(k);
    const pid_t pid = Spawn({"run", kSmoke, "--jobs", "2", "--quiet", "--out", out.string()}, d / "log");
    std::this_thread::sleep_for(moment);
    ::kill(pid, SIGKILL);
    Wait(pid);
    ASSERT_EQ(Cli({"run", kSmoke, "--jobs", "2", "--quiet", "--resume", "--out", out.string()}, d / "log2"), 0)
        << "killed after " << moment.count() << " us: " << Slurp(d / "log2");
    ExpectSameAsFull(out);
    fs::remove_all(out);
  }
}

// A sweep long enough to be caught running: two PSO runs of 10^6 rollouts each.
std::string WriteLongSuite(const TempDir& dir) {
  const fs::path path = dir / "long.toml";
  std::ofstream(path) << "name = \"long\"\nrepetitions = 2\n[budget]\nmax_cost = 1000000\n[[cases]]\nfile = \""
                      << PENDUBENCH_SOURCE_DIR << "/experiments/cases/case_a.toml\"\n[[optimizers]]\nname = \"pso\"\n";
  return path.string();
}

// The holder's pid as the lock file names it, once it is there.
bool WaitForLockHolder(const fs::path& lock, pid_t pid) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  const std::string want = "pid " + std::to_string(pid) + ",";
  while (std::chrono::steady_clock::now() < deadline) {
    if (Slurp(lock).rfind(want, 0) == 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

TEST(RunnerCli, ALiveSweepLocksItsFolderAndAStaleLockIsTakenOver) {
  TempDir d;
  const std::string suite = WriteLongSuite(d);
  const fs::path out = d / "l";
  const pid_t first = Spawn({"run", suite, "--jobs", "1", "--quiet", "--out", out.string()}, d / "log");
  ASSERT_TRUE(WaitForLockHolder(out / "run.lock", first)) << Slurp(d / "log");
  for (const bool resume : {true, false}) {
    std::vector<std::string> args = {"run", suite, "--quiet", "--out", out.string()};
    if (resume) args.push_back("--resume");
    EXPECT_EQ(Cli(args, d / "log2"), 2);
    EXPECT_NE(Slurp(d / "log2").find(out.string() + ": in use by a running sweep (pid " + std::to_string(first)),
              std::string::npos)
        << Slurp(d / "log2");
  }
  ::kill(first, SIGKILL);
  Wait(first);
  ASSERT_TRUE(fs::exists(out / "run.lock"));  // left behind by kill -9: stale, so taken over
  const pid_t second = Spawn({"run", suite, "--jobs", "1", "--quiet", "--resume", "--out", out.string()}, d / "log3");
  EXPECT_TRUE(WaitForLockHolder(out / "run.lock", second)) << Slurp(d / "log3");
  ::kill(second, SIGKILL);
  Wait(second);
  EXPECT_EQ(Slurp(d / "log3"), "");  // took the lock without a complaint
}

TEST_F(SmokeRun, ResumeWithoutAManifestKeepsOnlyRowsOfThisSuite) {
  TempDir d;
  fs::copy(Full(), d / "r");
  fs::remove(d / "r/manifest.json");
  // Rows 0-5 kept; row 3's seed altered, as if from another suite: it must be run again.
  std::istringstream in(Slurp(Full() / "runs.csv"));
  std::string line, kept;
  const std::string seed3 = ReadCsv((Full() / "runs.csv").string()).rows[3][8];
  for (int i = 0; i < 7 && std::getline(in, line); ++i) {
    if (i == 4) line.replace(line.find("," + seed3 + ","), seed3.size() + 2, ",12345,");
    kept += line + "\n";
  }
  std::ofstream(d / "r/runs.csv", std::ios::trunc) << kept;
  ASSERT_EQ(Cli({"run", kSmoke, "--jobs", "2", "--resume", "--out", (d / "r").string()}, d / "log"), 0)
      << Slurp(d / "log");
  EXPECT_NE(Slurp(d / "log").find("manifest.json is missing"), std::string::npos) << Slurp(d / "log");
  EXPECT_NE(Slurp(d / "log").find("11 runs finished"), std::string::npos) << Slurp(d / "log");
  ExpectSameAsFull(d / "r");
  EXPECT_TRUE(fs::exists(d / "r/manifest.json"));
}

TEST_F(SmokeRun, InterruptFinishesRunningRunsAndExits130) {
  TempDir d;
  const fs::path out = d / "i";
  const pid_t pid = Spawn({"run", kSmoke, "--jobs", "1", "--out", out.string()}, d / "log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline && (!fs::exists(out / "runs.csv") || Lines(out / "runs.csv") < 3))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGINT);
  const int code = Wait(pid);
  const int rows = Lines(out / "runs.csv") - 1;
  if (rows < 16) {  // it was still going when the signal came
    EXPECT_EQ(code, 130) << Slurp(d / "log");
    EXPECT_NE(Slurp(d / "log").find("interrupted"), std::string::npos);
  }
  const std::string text = Slurp(out / "runs.csv");
  EXPECT_EQ(text.back(), '\n');  // no partial row
  ASSERT_EQ(Cli({"run", kSmoke, "--quiet", "--jobs", "2", "--resume", "--out", out.string()}, d / "log2"), 0);
  ExpectSameAsFull(out);
}

TEST_F(SmokeRun, ReportWritesTablesForEveryGroupAndVariant) {
  TempDir d;
  fs::copy(Full(), d / "r");
  ASSERT_EQ(Cli({"report", (d / "r").string(), "--no-figures"}, d / "log"), 0) << Slurp(d / "log");
  const CsvTable s = ReadCsv((d / "r/summary.csv").string());
  ASSERT_EQ(s.rows.size(), 4u);                 // {paper, targets} x {pso, pso-reflect}
  EXPECT_EQ(s.rows[0][s.Column("runs")], "4");  // 2 instances x 2 repetitions
  EXPECT_EQ(s.rows[0][s.Column("instances")], "2");
  const std::string md = Slurp(d / "r/summary.md"), tex = Slurp(d / "r/summary.tex");
  EXPECT_NE(md.find("## Group paper (8 runs on 2 instances)"), std::string::npos);
  EXPECT_NE(tex.find("\\toprule"), std::string::npos);
  EXPECT_NE(tex.find("pso-reflect"), std::string::npos);
  for (const char* f : {"ecdf.csv", "convergence.csv", "perf_profile.csv", "data_profile.csv", "ranksum.csv"})
    EXPECT_GT(Lines(d / "r" / f), 1) << f;
  EXPECT_EQ(LatexEscape("a_b & 50% #1 {x} ~^\\"),
            "a\\_b \\& 50\\% \\#1 \\{x\\} \\textasciitilde{}\\textasciicircum{}\\textbackslash{}");
}

TEST_F(SmokeRun, ReportWithoutPythonSaysSoAndWritesTheRest) {
  TempDir d;
  fs::copy(Full(), d / "r");
  ReportOptions o;
  o.python = (d / "no-python").string();
  const ReportOutcome r = WriteReport((d / "r").string(), o);
  EXPECT_NE(r.figures_note.find("figures skipped"), std::string::npos) << r.figures_note;
  EXPECT_TRUE(fs::exists(d / "r/summary.tex"));
  EXPECT_FALSE(fs::exists(d / "r/figures"));
  EXPECT_EQ(Cli({"report", (d / "nothing").string()}, d / "log"), 2);
  EXPECT_NE(Slurp(d / "log").find("runs.csv: missing"), std::string::npos) << Slurp(d / "log");
}

TEST(RunnerCli, BadSuiteExitsTwoAndLeavesExistingRowsAlone) {
  TempDir d;
  fs::create_directories(d / "out");
  const std::string sentinel = "run,suite\n0,earlier\n";
  std::ofstream(d / "out/runs.csv") << sentinel;
  std::ofstream(d / "bad.toml") << "name = \"bad\"\nrepetitions = 0\n[budget]\nmax_cost = 10\n";
  EXPECT_EQ(Cli({"run", (d / "bad.toml").string(), "--out", (d / "out").string()}, d / "log"), 2);
  EXPECT_NE(Slurp(d / "log").find((d / "bad.toml").string() + ": repetitions: "), std::string::npos)
      << Slurp(d / "log");
  // A good suite into a folder that already has runs.csv, without --resume: refused, untouched.
  EXPECT_EQ(Cli({"run", kSmoke, "--out", (d / "out").string()}, d / "log2"), 2);
  EXPECT_NE(Slurp(d / "log2").find("--resume"), std::string::npos);
  EXPECT_EQ(Slurp(d / "out/runs.csv"), sentinel);
}

TEST(RunnerCli, ResumeRefusesAChangedSuiteOrCaseFile) {
  // A copy of the smoke suite and its case files, made smaller (4 instances -> 3, 1 repetition).
  TempDir d;
  fs::create_directories(d / "suites");
  fs::copy(fs::path(PENDUBENCH_SOURCE_DIR) / "experiments/cases", d / "cases");
  std::string small = Slurp(kSmoke);
  small.replace(small.find("repetitions = 2"), 15, "repetitions = 1");
  small.replace(small.find("instances = 2"), 13, "instances = 1");
  const fs::path suite = d / "suites/smoke.toml";
  std::ofstream(suite) << small;
  const std::vector<std::string> resume = {"run", suite.string(), "--quiet", "--resume", "--out", (d / "o").string()};
  ASSERT_EQ(Cli({"run", suite.string(), "--quiet", "--shard", "1/1", "--out", (d / "o").string()}, d / "log"), 0)
      << Slurp(d / "log");
  EXPECT_EQ(Cli(resume, d / "log1"), 0);  // nothing changed: nothing to do
  std::ofstream(suite, std::ios::app) << "# edited\n";
  EXPECT_EQ(Cli(resume, d / "log2"), 2);
  EXPECT_NE(Slurp(d / "log2").find("the suite changed"), std::string::npos) << Slurp(d / "log2");
  std::ofstream(suite, std::ios::trunc) << small;
  std::ofstream(d / "cases/case_b.toml", std::ios::app) << "# edited\n";
  EXPECT_EQ(Cli(resume, d / "log3"), 2);
  EXPECT_NE(Slurp(d / "log3").find("a case file of the suite changed"), std::string::npos) << Slurp(d / "log3");
  // A folder written by another build (here: another commit in the manifest) is refused too.
  std::ofstream(d / "cases/case_b.toml", std::ios::trunc)
      << Slurp(fs::path(PENDUBENCH_SOURCE_DIR) / "experiments/cases/case_b.toml");
  EXPECT_EQ(Cli(resume, d / "log4"), 0);
  std::string manifest = Slurp(d / "o/manifest.json");
  const size_t at = manifest.find("\"git_commit\": \"", manifest.find("\"build\""));
  ASSERT_NE(at, std::string::npos) << manifest;
  manifest.insert(at + 15, "0000");
  std::ofstream(d / "o/manifest.json", std::ios::trunc) << manifest;
  EXPECT_EQ(Cli(resume, d / "log5"), 2);
  EXPECT_NE(Slurp(d / "log5").find("was written by another build"), std::string::npos) << Slurp(d / "log5");
}

TEST(RunnerCli, ResumeAcceptsAManifestWithoutResolvedInstancesAndRefusesChangedOnes) {
  TempDir d;
  std::string small = Slurp(kSmoke);
  small.replace(small.find("repetitions = 2"), 15, "repetitions = 1");
  small.replace(small.find("instances = 2"), 13, "instances = 1");
  for (const char* c : {"case_a", "case_b"})
    small.replace(small.find(std::string("../cases/") + c), 9,
                  std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/");
  const fs::path suite = d / "smoke.toml", manifest = d / "o/manifest.json";
  std::ofstream(suite) << small;
  const std::vector<std::string> resume = {"run", suite.string(), "--quiet", "--resume", "--out", (d / "o").string()};
  ASSERT_EQ(Cli({"run", suite.string(), "--quiet", "--out", (d / "o").string()}, d / "log"), 0) << Slurp(d / "log");
  // A manifest written before resolved_instances was recorded: accepted, and rewritten with it.
  nlohmann::json m = nlohmann::json::parse(Slurp(manifest));
  ASSERT_EQ(m["resolved_instances"].size(), 3u);
  m.erase("resolved_instances");
  std::ofstream(manifest, std::ios::trunc) << m.dump(2);
  EXPECT_EQ(Cli(resume, d / "log1"), 0) << Slurp(d / "log1");
  m = nlohmann::json::parse(Slurp(manifest));
  ASSERT_EQ(m["resolved_instances"].size(), 3u);
  // A recorded instance that the suite now resolves otherwise: refused, naming it.
  m["resolved_instances"][2]["sha256"] = std::string(64, '0');
  std::ofstream(manifest, std::ios::trunc) << m.dump(2);
  EXPECT_EQ(Cli(resume, d / "log2"), 2);
  EXPECT_NE(Slurp(d / "log2").find("records instance 3 (targets#1) with other resolved start, target or model"),
            std::string::npos)
      << Slurp(d / "log2");
}

// Test optimizers: one that throws, one that records how many of it run at once.
std::atomic<int> g_serial_now{0}, g_serial_max{0};

class Throwing : public Optimizer {
  SearchOutcome Search(Objective&, const RunContext&) const override { throw std::runtime_error("library exploded"); }
};
class Serial : public Optimizer {
  SearchOutcome Search(Objective& objective, const RunContext&) const override {
    const int now = ++g_serial_now;
    int seen = g_serial_max.load();
    while (now > seen && !g_serial_max.compare_exchange_weak(seen, now)) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // overlap if the scheduler allowed it
    const Bounds b = objective.bounds();
    std::vector<double> mid(b.lower.size());
    for (size_t j = 0; j < mid.size(); ++j) mid[j] = 0.5 * (b.lower[j] + b.upper[j]);
    objective.Evaluate(mid);
    --g_serial_now;
    return {Status::kStalled, "done"};
  }
};

void RegisterTestOptimizers() {
  static const bool once = [] {
    OptimizerInfo t;
    t.name = "test.throws";
    t.description = "throws from its search";
    t.family = "test";
    RegisterOptimizer(t, [](const OptionMap&) { return std::make_unique<Throwing>(); });
    OptimizerInfo s = t;
    s.name = "test.serial";
    s.serial_only = true;
    RegisterOptimizer(s, [](const OptionMap&) { return std::make_unique<Serial>(); });
    return true;
  }();
  (void)once;
}

TEST(RunnerInProcess, AnExceptionBecomesABackendErrorRowAndTheSweepGoesOn) {
  RegisterTestOptimizers();
  TempDir d;
  std::ofstream(d / "s.toml") << "name = \"ex\"\nrepetitions = 4\n[budget]\nmax_cost = 40\n[[cases]]\nfile = \""
                              << PENDUBENCH_SOURCE_DIR << "/experiments/cases/case_a.toml\"\n"
                              << "[[optimizers]]\nname = \"test.throws\"\n[[optimizers]]\nname = \"test.serial\"\n"
                              << "[[optimizers]]\nname = \"pso\"\noptions = { swarm_size = 4 }\n";
  const Suite suite = LoadSuite((d / "s.toml").string());
  EXPECT_TRUE(suite.variants[1].serial_only);
  RunnerOptions o;
  o.out_dir = (d / "out").string();
  o.jobs = 3;
  o.progress = false;
  const SweepOutcome r = RunSweep(suite, o);
  EXPECT_EQ(r.finished, 12);
  EXPECT_EQ(r.errors, 4);
  EXPECT_EQ(g_serial_max.load(), 1);  // never two serial-only runs at once
  const CsvTable t = ReadCsv((d / "out/runs.csv").string());
  ASSERT_EQ(t.rows.size(), 12u);
  EXPECT_EQ(t.rows[0][t.Column("status")], "backend_error");
  EXPECT_EQ(t.rows[0][t.Column("message")], "the backend threw: library exploded");
  EXPECT_EQ(t.rows[0][t.Column("success")], "0");
  EXPECT_EQ(t.rows[4][t.Column("status")], "stalled");
  EXPECT_EQ(t.rows[11][t.Column("rollouts")], "40");
}

// Variants added after loading (the Python runner's) are numbered after the file's runs, run alone
// with RunnerOptions::labels, and merge with a run of the file's own variants.
// A seed-independent method (DIRECT-L) runs once per instance, the manifest says so, and the
// report counts its runs as instances and marks it.
TEST(RunnerInProcess, SeedIndependentVariantRunsOncePerInstanceAndIsMarked) {
  TempDir d;
  Suite suite = LoadSuite(kSmoke);
  suite.variants.resize(1);
  OptimizerVariant direct;
  direct.label = "direct";
  direct.optimizer = "nlopt.gn_direct_l";
  direct.seed_independent = FindOptimizer(direct.optimizer).seed_independent;
  ASSERT_TRUE(direct.seed_independent);
  suite.variants.push_back(direct);
  suite.file_variants = 2;
  RunnerOptions o;
  o.progress = false;
  o.out_dir = (d / "r").string();
  const int instances = static_cast<int>(suite.instances.size());
  EXPECT_EQ(RunSweep(suite, o).finished, instances * suite.repetitions + instances);
  EXPECT_NE(Slurp(d / "r/manifest.json").find("\"seed_independent\": true"), std::string::npos);
  ReportOptions ro;
  ro.figures = false;
  WriteReport((d / "r").string(), ro);
  const CsvTable s = ReadCsv((d / "r/summary.csv").string());
  int marked = 0;
  for (const auto& row : s.rows) {
    const bool is_direct = row[s.Column("label")] == "direct";
    EXPECT_EQ(row[s.Column("seed_independent")], is_direct ? "1" : "0");
    if (is_direct) {
      EXPECT_EQ(row[s.Column("runs")], row[s.Column("instances")]);
      ++marked;
    }
  }
  EXPECT_EQ(marked, 2);  // groups paper and targets
  EXPECT_NE(Slurp(d / "r/summary.md").find("| direct (1 run per instance) | nlopt.gn_direct_l |"), std::string::npos);
}

TEST(RunnerInProcess, AddedVariantsFollowTheFilesRunsAndMerge) {
  TempDir d;
  const Suite file = LoadSuite(kSmoke);
  Suite suite = file;
  OptimizerVariant extra = suite.variants[0];
  extra.label = "added";
  suite.variants.push_back(extra);
  const std::vector<RunSpec> base = MakeRunList(file), all = MakeRunList(suite);
  const int per_variant = static_cast<int>(suite.instances.size()) * suite.repetitions;
  ASSERT_EQ(all.size(), base.size() + per_variant);
  for (size_t i = 0; i < base.size(); ++i) {
    EXPECT_EQ(all[i].seed, base[i].seed);
    EXPECT_EQ(all[i].variant, base[i].variant);
  }
  for (size_t i = base.size(); i < all.size(); ++i) {
    EXPECT_EQ(suite.variants[all[i].variant].label, "added");
    EXPECT_EQ(all[i].seed, RunSeed(suite.name, suite.instances[all[i].instance].family,
                                   suite.instances[all[i].instance].instance, "added", all[i].repetition));
  }
  RunnerOptions o;
  o.progress = false;
  o.out_dir = (d / "file").string();
  RunSweep(file, o);
  o.out_dir = (d / "added").string();
  o.labels = {"added"};
  EXPECT_EQ(RunSweep(suite, o).finished, per_variant);
  const CsvTable added = ReadCsv((d / "added/runs.csv").string());
  ASSERT_EQ(added.rows.size(), static_cast<size_t>(per_variant));
  EXPECT_EQ(added.rows[0][added.Column("run")], std::to_string(base.size()));
  MergeRuns({(d / "file").string(), (d / "added").string()}, (d / "merged").string());
  EXPECT_EQ(ReadCsv((d / "merged/runs.csv").string()).rows.size(), all.size());
  const std::string manifest = Slurp(d / "merged/manifest.json");
  EXPECT_NE(manifest.find("\"added\""), std::string::npos);
  o.labels = {"nobody"};
  o.out_dir = (d / "none").string();
  EXPECT_THROW(RunSweep(suite, o), std::invalid_argument);
}

}  // namespace
}  // namespace pendubench
