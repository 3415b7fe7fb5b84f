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

// A tiny suite of the paper's shape: the job writes a run folder of it (report reads it) and every
// table of its own.
TEST(PaperJob, TinyRunWritesARunFolderAndEveryTable) {
  const fs::path dir = fs::temp_directory_path() / ("pendubench_paper_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cases = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases";
  const fs::path suite = dir / "paper.toml";
  std::ofstream(suite) << "name = \"paper\"\nseeds = \"numbered\"\nrepetitions = 2\n[budget]\nmax_cost = 400\n"
                          "[[cases]]\nfile = \""
                       << cases << "/case_a.toml\"\n[[cases]]\nfile = \"" << cases
                       << "/case_b.toml\"\n[[optimizers]]\nlabel = \"paper\"\nname = \"pso\"\n"
                          "[[optimizers]]\nlabel = \"swarm20\"\nname = \"pso\"\noptions = { swarm_size = 20 }\n"
                          "repetitions = 1\nmax_cost = 200\ncases = [\"case_a\"]\n";
  const fs::path out = dir / "out";
  int code = 0;
  RunCli("paper --suite " + suite.string() + " --cases " + cases + " --out " + out.string() +
             " --threads 2 --sample-dt 0.05",
         &code);
  ASSERT_EQ(code, 0);
  for (const char* f :
       {"README.md", "runs.csv", "trace.csv", "manifest.json", "settings.csv", "settings.md", "settings.tex",
        "case_a_printed.csv", "case_a_printed.tex", "case_a_theta.csv", "case_c.csv", "case_c.tex",
        "case_c_gain_sweep.csv", "trajectories/case_a_pso.csv", "trajectories/case_a_printed.csv",
        "trajectories/case_b_pso.csv", "trajectories/case_c_printed_off.csv", "trajectories/case_c_printed_on.csv",
        "trajectories/case_c_pso_on.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // 2 seeds x 2 cases + 1 sweep run, plus the header; seeds 1 and 2 as numbered.
  const std::string runs = ReadFile(out / "runs.csv");
  EXPECT_EQ(std::count(runs.begin(), runs.end(), '\n'), 1 + 4 + 1);
  EXPECT_EQ(runs.rfind("run,suite,group,case,", 0), 0u);
  EXPECT_NE(runs.find(",paper,pso,1,2,"), std::string::npos) << runs;  // repetition 1, seed 2
  EXPECT_NE(ReadFile(out / "settings.tex").find("\\toprule"), std::string::npos);
  const std::string readme = ReadFile(out / "README.md");
  EXPECT_NE(readme.find("## Case C"), std::string::npos);
  EXPECT_NE(readme.find("--suite " + suite.string()), std::string::npos) << "names the command that made it";
  // Case C states where its observer gain came from.
  const std::string c = ReadFile(out / "case_c.csv");
  EXPECT_NE(c.find("rule c = 2 a3 max abs(q2')"), std::string::npos);
  // The folder is a run folder: report reads it.
  RunCli("report " + out.string() + " --no-figures", &code);
  EXPECT_EQ(code, 0);
  EXPECT_TRUE(fs::exists(out / "summary.csv"));
  fs::remove_all(dir);
}

TEST(PaperJob, RejectsBadOptions) {
  PaperJobOptions o;
  o.threads = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  int code = 0;
  RunCli("paper --threads 0 --out /nonexistent/never", &code);
  EXPECT_EQ(code, 2);
}

}  // namespace
}  // namespace pendubench
