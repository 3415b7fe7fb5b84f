// The IOHprofiler export read back: every exported run against runs.csv, every .dat block against
// trace.csv, on a real sweep of the smoke suite.
#include "experiments/analysis/export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "experiments/record/csv.h"
#include "experiments/suite/runner.h"
#include "experiments/suite/suite.h"

namespace pendubench {
namespace {

namespace fs = std::filesystem;

class ExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("pendubench_export_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    RunnerOptions o;
    o.out_dir = (root_ / "runs").string();
    o.jobs = 2;
    o.progress = false;
    RunSweep(LoadSuite(std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/suites/smoke.toml"), o);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static inline fs::path root_;
};

std::vector<std::vector<std::pair<long, double>>> DatBlocks(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::vector<std::pair<long, double>>> blocks;
  while (std::getline(in, line)) {
    if (line == "evaluations raw_y") {
      blocks.emplace_back();
      continue;
    }
    std::istringstream s(line);
    long e;
    double y;
    s >> e >> y;
    EXPECT_FALSE(s.fail()) << p << ": " << line;
    EXPECT_FALSE(blocks.empty()) << p << ": a row before the first header";
    if (!blocks.empty()) blocks.back().push_back({e, y});
  }
  return blocks;
}

TEST_F(ExportTest, FilesMatchRunsAndTrace) {
  const fs::path out = root_ / "ioh";
  const ExportOutcome outcome = ExportIoh((root_ / "runs").string(), out.string());
  const CsvTable runs = ReadCsv((root_ / "runs" / "runs.csv").string());
  const CsvTable trace = ReadCsv((root_ / "runs" / "trace.csv").string());
  ASSERT_EQ(outcome.runs + outcome.skipped, static_cast<int>(runs.rows.size()));
  EXPECT_EQ(outcome.skipped, 0);  // every smoke run evaluates

  std::map<int, std::vector<std::pair<long, double>>> by_run;
  for (const auto& t : trace.rows)
    by_run[std::stoi(t[trace.Column("run")])].push_back(
        {std::stol(t[trace.Column("cost")]), std::stod(t[trace.Column("ft")])});
  // Expected runs per (label, case), in run order.
  std::map<std::pair<std::string, std::string>, std::vector<const std::vector<std::string>*>> expected;
  for (const auto& r : runs.rows) expected[{r[runs.Column("label")], r[runs.Column("case")]}].push_back(&r);

  int seen = 0;
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    const nlohmann::json j = nlohmann::json::parse(in);
    const std::string label = j["algorithm"]["name"], family = j["function_name"];
    EXPECT_EQ(entry.path().parent_path().filename().string(), label);
    EXPECT_EQ(j["suite"], "smoke");
    EXPECT_FALSE(j["maximization"].get<bool>());
    EXPECT_EQ(j["attributes"], nlohmann::json({"evaluations", "raw_y"}));
    // The smoke suite's family names are file-name safe, so function_name is the case column.
    const auto& rows = expected.at({label, family});
    ASSERT_EQ(j["scenarios"].size(), 1u);
    const nlohmann::json& scenario = j["scenarios"][0];
    const auto blocks = DatBlocks(entry.path().parent_path() / scenario["path"].get<std::string>());
    ASSERT_EQ(scenario["runs"].size(), rows.size());
    ASSERT_EQ(blocks.size(), rows.size());
    for (size_t k = 0; k < rows.size(); ++k) {
      const auto& row = *rows[k];
      const nlohmann::json& run = scenario["runs"][k];
      EXPECT_EQ(scenario["dimension"].get<int>(), std::stoi(row[runs.Column("dimension")]));
      EXPECT_EQ(run["evals"].get<long>(), std::stol(row[runs.Column("cost")]));
      EXPECT_EQ(run["best"]["y"].get<double>(), std::stod(row[runs.Column("ft")]));
      EXPECT_EQ(run["verified_ft"].get<double>(), std::stod(row[runs.Column("verified_ft")]));
      EXPECT_EQ(run["success"].get<double>(), std::stod(row[runs.Column("success")]));
      EXPECT_EQ(run["instance"].get<int>(), std::max(1, std::stoi(row[runs.Column("instance")])));
      // The free parameters: w, A1..A4, phi2..phi4 (phi1 = 0 is fixed), the scenario's dimension.
      ASSERT_EQ(run["best"]["x"].size(), 8u);
      EXPECT_EQ(run["best"]["x"][0].get<double>(), std::stod(row[runs.Column("w")]));
      EXPECT_EQ(run["best"]["x"][5].get<double>(), std::stod(row[runs.Column("phi2")]));
      // The .dat block is the run's trace, exactly; cost rises, best-so-far ft falls.
      const auto& want = by_run.at(std::stoi(row[runs.Column("run")]));
      EXPECT_EQ(blocks[k], want);
      for (size_t i = 1; i < blocks[k].size(); ++i) {
        EXPECT_GT(blocks[k][i].first, blocks[k][i - 1].first);
        EXPECT_LE(blocks[k][i].second, blocks[k][i - 1].second);
      }
      EXPECT_EQ(blocks[k].back().first, run["evals"].get<long>());
      EXPECT_EQ(blocks[k].back().second, run["best"]["y"].get<double>());
      EXPECT_LE(run["best"]["evals"].get<long>(), run["evals"].get<long>());
      ++seen;
    }
  }
  EXPECT_EQ(seen, static_cast<int>(runs.rows.size()));
}

// A chain suite (a series per active joint, named parameter columns, err_q3 and dq3 among them):
// every run's x has the scenario's dimension and holds the free parameters by name.
TEST(ExportChains, EveryRunsXHasTheScenariosDimension) {
  const fs::path root = fs::temp_directory_path() / ("pendubench_export_chain_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const std::string cases = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/";
  std::ofstream(root / "suite.toml") << "name = \"chains\"\n[budget]\nmax_cost = 300\n"
                                        "[[cases]]\nfile = \"" +
                                            cases +
                                            "three_link_passive_middle.toml\"\n"
                                            "[[cases]]\nfile = \"" +
                                            cases +
                                            "four_link_passive_third.toml\"\n"
                                            "[[optimizers]]\nname = \"pso\"\n";
  const Suite suite = LoadSuite((root / "suite.toml").string());
  RunnerOptions o;
  o.out_dir = (root / "runs").string();
  o.progress = false;
  RunSweep(suite, o);
  ExportIoh(o.out_dir, (root / "ioh").string());
  const CsvTable runs = ReadCsv(o.out_dir + "/runs.csv");
  int checked = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root / "ioh")) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const auto& scenario : j["scenarios"])
      for (const auto& run : scenario["runs"]) {
        const auto& row = *std::find_if(runs.rows.begin(), runs.rows.end(), [&](const auto& r) {
          return r[runs.Column("case")] == j["function_name"].get<std::string>();
        });
        const SuiteInstance& inst = suite.instances[row[runs.Column("case")] == suite.instances[0].family ? 0 : 1];
        const std::vector<std::string> names = inst.problem_case.layout.free_names();
        ASSERT_EQ(run["best"]["x"].size(), static_cast<size_t>(scenario["dimension"].get<int>()));
        ASSERT_EQ(names.size(), run["best"]["x"].size());
        for (size_t k = 0; k < names.size(); ++k)
          EXPECT_EQ(run["best"]["x"][k].get<double>(), std::stod(row[runs.Column(names[k])])) << names[k];
        ++checked;
      }
  }
  EXPECT_EQ(checked, 2);
  fs::remove_all(root);
}

TEST_F(ExportTest, RefusesBadInput) {
  const fs::path out = root_ / "again";
  ExportIoh((root_ / "runs").string(), out.string());
  try {
    ExportIoh((root_ / "runs").string(), out.string());
    ADD_FAILURE() << "a non-empty --out was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not empty"), std::string::npos) << e.what();
  }
  try {
    ExportIoh((root_ / "nowhere").string(), (root_ / "x").string());
    ADD_FAILURE() << "a missing run folder was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere/runs.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pendubench
