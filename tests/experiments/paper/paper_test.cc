// The paper job and the solve CLI end to end, with tiny budgets: the files and keys they promise.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "experiments/paper/paper.h"

namespace pendubench {
namespace {

namespace fs = std::filesystem;

std::string RunCli(const std::string& args, int* code) {
  const std::string cmd = std::string(PENDUBENCH_BINARY) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  *code = WEXITSTATUS(pclose(p));
  return out;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SolveCli, JsonHasTheDocumentedKeys) {
  int code = 0;
  const std::string out = RunCli(
      std::string("solve ") + PENDUBENCH_SOURCE_DIR + "/experiments/cases/case_a.toml --seed 3 --budget 200 --json",
      &code);
  ASSERT_EQ(code, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  for (const char* key : {"status", "theta", "verified", "rollouts", "derivative_rollouts", "wall_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["status"], "budget_exhausted");
  EXPECT_EQ(j["rollouts"], 200);
  EXPECT_EQ(j["derivative_rollouts"], 0);
  for (const char* p : {"w", "A1", "A4", "phi1", "phi4"}) EXPECT_TRUE(j["theta"].contains(p)) << p;
  EXPECT_EQ(j["theta"]["phi1"], 0.0);  // fixed parameters are listed too
  for (const char* key : {"ok", "integrator", "q1", "q2", "dq1", "dq2", "E", "ft", "err_q1", "err_q2", "tf_s",
                          "peak_torque_nm", "effort"})
    EXPECT_TRUE(j["verified"].contains(key)) << key;
  EXPECT_EQ(j["verified"]["integrator"], "cvodes");
}

TEST(PaperJob, TinyRunWritesEveryFile) {
  const fs::path dir = fs::temp_directory_path() / ("pendubench_paper_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  int code = 0;
  RunCli(std::string("paper --cases ") + PENDUBENCH_SOURCE_DIR + "/experiments/cases --out " + dir.string() +
             " --seeds 2 --budget 400 --sweep-seeds 1 --sweep-budget 200 --threads 2 --sample-dt 0.05",
         &code);
  ASSERT_EQ(code, 0);
  for (const char* f :
       {"README.md", "runs.csv", "summary.csv", "summary.md", "summary.tex", "convergence.csv", "case_a_printed.csv",
        "case_a_printed.tex", "case_a_theta.csv", "case_c.csv", "case_c.tex", "case_c_gain_sweep.csv",
        "trajectories/case_a_pso.csv", "trajectories/case_a_printed.csv", "trajectories/case_b_pso.csv",
        "trajectories/case_c_printed_off.csv", "trajectories/case_c_printed_on.csv", "trajectories/case_c_pso_on.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // 2 seeds x 2 cases + 5 sweep settings x 1 seed, plus the header.
  const std::string runs = ReadFile(dir / "runs.csv");
  EXPECT_EQ(std::count(runs.begin(), runs.end(), '\n'), 1 + 4 + 5);
  EXPECT_EQ(runs.rfind("case,setting,seed,status,success,", 0), 0u);
  EXPECT_NE(ReadFile(dir / "summary.tex").find("\\toprule"), std::string::npos);
  const std::string readme = ReadFile(dir / "README.md");
  EXPECT_NE(readme.find("## Case C"), std::string::npos);
  EXPECT_NE(readme.find("--seeds 2"), std::string::npos) << "names the command that made it";
  // Case C states where its observer gain came from.
  const std::string c = ReadFile(dir / "case_c.csv");
  EXPECT_NE(c.find("rule c = 2 a3 max abs(q2')"), std::string::npos);
  fs::remove_all(dir);
}

TEST(PaperJob, RejectsBadOptions) {
  PaperJobOptions o;
  o.seeds = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  int code = 0;
  RunCli("paper --seeds 0 --out /nonexistent/never", &code);
  EXPECT_EQ(code, 2);
}

}  // namespace
}  // namespace pendubench
