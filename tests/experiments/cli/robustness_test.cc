// `pendubench robustness` as a user runs it: the same spec gives the same files whatever --jobs, a
// study cut short completes with --resume to the same bytes, zero mismatch and zero disturbance give
// the solution's nominal terminal figures, a chain solution runs, a runs folder's verified successes
// are its solutions, and a bad spec is refused with its file and key, exit code 2 and nothing written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.h"
#include "experiments/record/csv.h"

namespace robustness_test {

namespace fs = std::filesystem;
using pendubench::testing::CliRun;
using pendubench::testing::Pendubench;

std::string Source(const std::string& rel) { return std::string(PENDUBENCH_SOURCE_DIR) + "/" + rel; }

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A fresh folder per test, removed at the end.
class Robustness : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pendubench_robustness_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Spec(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string Out(const std::string& name) { return (dir_ / name).string(); }
  fs::path dir_;
};

const std::string kCaseA = "[[solutions]]\ncase = \"" + Source("experiments/cases/case_a.toml") +
                           "\"\ntheta_file = \"" + Source("experiments/robustness/case_a_solution.toml") + "\"\n";
const std::string kChain = "[[solutions]]\ncase = \"" + Source("experiments/cases/three_link_passive_middle.toml") +
                           "\"\ntheta_file = \"" + Source("results/nlink/solutions/three_link_passive_middle.toml") +
                           "\"\n";

// Every family, the observer off and on at the rule's gain, mismatch on: 1 x 8 settings x 3 samples.
// Top-level keys come before the first table.
const std::string kStudy =
    "samples = 3\nseed = 5\nhorizon_s = 4\nobserver = [\"off\", \"on\"]\ngains = [0]\n" + kCaseA +
    "[mismatch]\nrelative = 0.1\n"
    "[[disturbances]]\nfamily = \"constant\"\nmagnitudes = [0.2]\n"
    "[[disturbances]]\nfamily = \"sinusoid\"\nmagnitudes = [0.1]\nfrequency_rad_s = 2\n"
    "[[disturbances]]\nfamily = \"noise\"\nmagnitudes = [0.1]\ncutoff_rad_s = 5\ncomponents = 8\n"
    "[[disturbances]]\nfamily = \"impulse\"\nmagnitudes = [1.0]\ntime_s = 1\nwidth_s = 0.1\n";

const std::vector<std::string> kFiles{"samples.csv", "summary.csv", "summary.md", "summary.tex"};

TEST_F(Robustness, SameSpecSameFilesWhateverTheJobs) {
  const std::string spec = Spec("study.toml", kStudy);
  const CliRun a = Pendubench("robustness " + spec + " --out " + Out("a") + " --jobs 1 --quiet");
  const CliRun b = Pendubench("robustness " + spec + " --out " + Out("b") + " --jobs 2 --quiet");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  for (const std::string& f : kFiles) EXPECT_EQ(Slurp(dir_ / "a" / f), Slurp(dir_ / "b" / f)) << f;
  const pendubench::CsvTable t = pendubench::ReadCsv((dir_ / "a" / "samples.csv").string());
  ASSERT_EQ(t.rows.size(), 24u);
  const int status = t.Column("status"), gain = t.Column("gain"), observer = t.Column("observer");
  ASSERT_GE(t.Column("r_a3"), 0);
  EXPECT_LT(t.Column("r_m1"), 0);  // no chain in the study
  for (const auto& row : t.rows) {
    EXPECT_EQ(row[status], "ok") << row.back();
    EXPECT_EQ(row[gain].empty(), row[observer] == "off");
  }
  const nlohmann::json m = nlohmann::json::parse(Slurp(dir_ / "a" / "manifest.json"));
  EXPECT_EQ(m["complete"], true);
  EXPECT_EQ(m["spec"]["sha256"].get<std::string>().size(), 64u);
  EXPECT_EQ(pendubench::ReadCsv((dir_ / "a" / "summary.csv").string()).rows.size(), 8u);
}

// A closed loop the reference cannot integrate (a constant d1 of 1e150 N m) is a row with status
// numerical_failure, CVODES's reason and empty figures; the study completes, the other loops are
// unaffected and summary.csv counts the failure in its setting.
TEST_F(Robustness, AClosedLoopThatFailsIsAStatusInItsRowNotACrash) {
  const std::string spec =
      Spec("fail.toml", "samples = 1\nseed = 1\nhorizon_s = 3\nobserver = [\"off\"]\n" + kCaseA +
                            "[[disturbances]]\nfamily = \"constant\"\nmagnitudes = [0.1, 1e150]\n");
  const CliRun r = Pendubench("robustness " + spec + " --out " + Out("f") + " --jobs 2 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const pendubench::CsvTable t = pendubench::ReadCsv((dir_ / "f" / "samples.csv").string());
  ASSERT_EQ(t.rows.size(), 2u);
  const int status = t.Column("status"), message = t.Column("message"), error = t.Column("angle_error_tf");
  EXPECT_EQ(t.rows[0][status], "ok");
  EXPECT_FALSE(t.rows[0][error].empty());
  EXPECT_EQ(t.rows[1][status], "numerical_failure");
  EXPECT_NE(t.rows[1][message].find("CVODES"), std::string::npos) << t.rows[1][message];
  EXPECT_TRUE(t.rows[1][error].empty());
  const pendubench::CsvTable summary = pendubench::ReadCsv((dir_ / "f" / "summary.csv").string());
  ASSERT_EQ(summary.rows.size(), 2u);
  EXPECT_EQ(summary.rows[0][summary.Column("failed")], "0");
  EXPECT_EQ(summary.rows[1][summary.Column("failed")], "1");
  EXPECT_EQ(nlohmann::json::parse(Slurp(dir_ / "f" / "manifest.json"))["complete"], true);
}

TEST_F(Robustness, AStudyCutShortCompletesWithResumeToTheSameBytes) {
  const std::string spec = Spec("study.toml", kStudy);
  ASSERT_EQ(Pendubench("robustness " + spec + " --out " + Out("full") + " --jobs 2 --quiet").exit_code, 0);
  const CliRun part = Pendubench("robustness " + spec + " --out " + Out("cut") + " --jobs 2 --max-loops 7 --quiet");
  ASSERT_EQ(part.exit_code, 0) << part.err;
  EXPECT_FALSE(fs::exists(dir_ / "cut" / "samples.csv"));
  EXPECT_EQ(pendubench::ReadCsv((dir_ / "cut" / "samples.partial.csv").string()).rows.size(), 7u);
  // A kill mid-write leaves at most a truncated last line; it is dropped and run again.
  std::ofstream(dir_ / "cut" / "samples.partial.csv", std::ios::app) << "23,case_a_sol";
  // Without --resume the folder is refused and left as it was.
  const std::string before = Slurp(dir_ / "cut" / "samples.partial.csv");
  const CliRun again = Pendubench("robustness " + spec + " --out " + Out("cut") + " --quiet");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  EXPECT_EQ(Slurp(dir_ / "cut" / "samples.partial.csv"), before);
  const CliRun rest = Pendubench("robustness " + spec + " --out " + Out("cut") + " --jobs 1 --resume --quiet");
  ASSERT_EQ(rest.exit_code, 0) << rest.err;
  for (const std::string& f : kFiles) EXPECT_EQ(Slurp(dir_ / "full" / f), Slurp(dir_ / "cut" / f)) << f;
  EXPECT_FALSE(fs::exists(dir_ / "cut" / "samples.partial.csv"));
  // Another spec is refused on --resume.
  const std::string other = Spec("other.toml", kStudy + "\n# changed\n");
  EXPECT_EQ(Pendubench("robustness " + other + " --out " + Out("cut") + " --resume --quiet").exit_code, 2);
}

// The nominal figures of a solution: `simulate --reference --json` (the verification pair).
nlohmann::json Nominal(const std::string& case_file, const std::string& theta_file) {
  const CliRun r = Pendubench("simulate " + case_file + " --theta-file " + theta_file + " --reference --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

TEST_F(Robustness, ZeroMismatchAndNoDisturbanceGiveTheNominalTerminalFigures) {
  const std::string spec = Spec("nominal.toml", "samples = 2\nhorizon_s = 0\n" + kCaseA + kChain);
  const CliRun r = Pendubench("robustness " + spec + " --out " + Out("n") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const pendubench::CsvTable t = pendubench::ReadCsv((dir_ / "n" / "samples.csv").string());
  ASSERT_EQ(t.rows.size(), 4u);
  const nlohmann::json a =
      Nominal(Source("experiments/cases/case_a.toml"), Source("experiments/robustness/case_a_solution.toml"));
  const nlohmann::json c = Nominal(Source("experiments/cases/three_link_passive_middle.toml"),
                                   Source("results/nlink/solutions/three_link_passive_middle.toml"));
  const int ft = t.Column("ft_tf"), err = t.Column("angle_error_tf"), status = t.Column("status");
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const nlohmann::json& nominal = i < 2 ? a : c;
    ASSERT_EQ(t.rows[i][status], "ok");
    const double ft_loop = std::stod(t.rows[i][ft]);
    EXPECT_LE(ft_loop, 1e-10);
    EXPECT_NEAR(ft_loop, nominal["ft"].get<double>(), 1e-12);
    double largest = 0;
    for (int j = 1; nominal.contains("err_q" + std::to_string(j)); ++j)
      largest = std::max(largest, std::abs(nominal["err_q" + std::to_string(j)].get<double>()));
    // The samples are BDF closed loops, the nominal figure the verification's Adams-Moulton: two
    // methods at rtol 1e-12, 4.5e-9 rad apart on the three-link arm.
    EXPECT_NEAR(std::stod(t.rows[i][err]), largest, 2e-8);
  }
}

TEST_F(Robustness, AChainSolutionRunsUnderMismatchAndADisturbanceAtAnyJoint) {
  const std::string spec = Spec("chain.toml", "samples = 2\nhorizon_s = 4\n" + kChain +
                                                  "[mismatch]\nrelative = 0.05\n"
                                                  "[[disturbances]]\nfamily = \"constant\"\nmagnitudes = [0.05]\n"
                                                  "[[disturbances]]\nfamily = \"impulse\"\nmagnitudes = [0.5]\n"
                                                  "time_s = 1\nwidth_s = 0.2\njoint = 3\n");
  const CliRun r = Pendubench("robustness " + spec + " --out " + Out("c") + " --jobs 2 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const pendubench::CsvTable t = pendubench::ReadCsv((dir_ / "c" / "samples.csv").string());
  ASSERT_EQ(t.rows.size(), 4u);
  for (const auto& row : t.rows) {
    EXPECT_EQ(row[t.Column("status")], "ok") << row.back();
    EXPECT_EQ(row[t.Column("links")], "3");
    EXPECT_FALSE(row[t.Column("r_I3")].empty());
    EXPECT_LT(t.Column("r_a1"), 0);                               // no paper arm in the study
    EXPECT_GT(std::stod(row[t.Column("angle_error_tf")]), 1e-4);  // the perturbed arm misses the target
  }
  EXPECT_EQ(t.rows[2][t.Column("joint")], "3");
}

TEST_F(Robustness, ARunsFolderGivesItsVerifiedSuccesses) {
  // Two verified successes of results/comparison/cases and one failure, with its manifest.
  const fs::path runs = dir_ / "runs";
  fs::create_directories(runs);
  const pendubench::CsvTable all = pendubench::ReadCsv(Source("results/comparison/cases/runs.csv"));
  std::string csv = Slurp(Source("results/comparison/cases/runs.csv"));
  csv = csv.substr(0, csv.find('\n') + 1);
  int successes = 0, failures = 0;
  std::ifstream in(Source("results/comparison/cases/runs.csv"));
  std::string line;
  std::getline(in, line);
  for (size_t i = 0; i < all.rows.size() && std::getline(in, line); ++i) {
    const bool ok = all.rows[i][all.Column("success")] == "1";
    if ((ok && successes < 2) || (!ok && failures < 1)) {
      csv += line + "\n";
      (ok ? successes : failures)++;
    }
  }
  std::ofstream(runs / "runs.csv") << csv;
  nlohmann::json m = nlohmann::json::parse(Slurp(Source("results/comparison/cases/manifest.json")));
  m["suite"]["path"] = Source(m["suite"]["path"].get<std::string>());
  std::ofstream(runs / "manifest.json") << m.dump();
  const std::string spec = Spec("runs.toml", "runs = \"runs\"\nsamples = 1\nhorizon_s = 0\n");
  const CliRun r = Pendubench("robustness " + spec + " --out " + Out("r") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const pendubench::CsvTable t = pendubench::ReadCsv((dir_ / "r" / "samples.csv").string());
  ASSERT_EQ(t.rows.size(), 2u);
  for (const auto& row : t.rows) {
    EXPECT_EQ(row[t.Column("status")], "ok");
    EXPECT_LE(std::stod(row[t.Column("ft_tf")]), 1e-10);
    EXPECT_FALSE(row[t.Column("optimizer")].empty());
  }
}

TEST_F(Robustness, ABadSpecNamesItsFileAndKeyWithExitCode2AndWritesNothing) {
  struct Bad {
    std::string text, fragment;
  };
  const std::vector<Bad> bad{
      {"sample = 3\n" + kCaseA, "spec.toml: sample: "},
      {"samples = 0\n" + kCaseA, "spec.toml: samples: "},
      {kCaseA + "[[disturbances]]\nfamily = \"gust\"\nmagnitudes = [1]\n", "spec.toml: disturbances[0].family: "},
      {kCaseA + "[[disturbances]]\nfamily = \"sinusoid\"\nmagnitudes = [1]\n",
       "spec.toml: disturbances[0].frequency_rad_s: "},
      {kCaseA + "[[disturbances]]\nfamily = \"constant\"\n", "spec.toml: disturbances[0].magnitudes: "},
      {kCaseA + "[[disturbances]]\nfamily = \"constant\"\nmagnitudes = [1]\njoint = 2\n",
       "spec.toml: disturbances[0].joint: "},
      {kCaseA + "[mismatch]\nrelative = 2\n", "spec.toml: mismatch.relative: "},
      {"observer = [\"maybe\"]\n" + kCaseA, "spec.toml: observer: "},
      {"gains = [-1]\n" + kCaseA, "spec.toml: gains"},
      {"observer = [\"off\", \"on\"]\n" + kChain, "spec.toml: observer: \"on\" needs the paper's arm"},
      {kCaseA + "horizon_s = 3\n", "spec.toml: solutions[0].horizon_s: unknown key"},
      {"samples = 3\n", "spec.toml: solutions: missing"},
      {"runs = \"nowhere\"\n", "spec.toml: runs: "},
  };
  for (const Bad& b : bad) {
    const std::string spec = Spec("spec.toml", b.text);
    const CliRun r = Pendubench("robustness " + spec + " --out " + Out("never"));
    EXPECT_EQ(r.exit_code, 2) << b.text;
    EXPECT_NE(r.err.find(b.fragment), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "never")) << b.text;
  }
}

}  // namespace robustness_test
