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
// table of its own, the files its README is made from (experiments/readme/paper.py), not the README.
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
       {"runs.csv", "trace.csv", "manifest.json", "settings.csv", "settings.md", "settings.tex", "case_a_printed.csv",
        "case_a_printed.tex", "case_a_theta.csv", "case_c.csv", "case_c.tex", "case_c_gain_sweep.csv", "job.csv",
        "trajectories/case_a_pso.csv", "trajectories/case_a_printed.csv", "trajectories/case_b_pso.csv",
        "trajectories/case_c_printed_off.csv", "trajectories/case_c_printed_on.csv", "trajectories/case_c_pso_on.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "README.md")) << "experiments/readme/readme.py makes it from the files";
  // 2 seeds x 2 cases + 1 sweep run, plus the header; seeds 1 and 2 as numbered.
  const std::string runs = ReadFile(out / "runs.csv");
  EXPECT_EQ(std::count(runs.begin(), runs.end(), '\n'), 1 + 4 + 1);
  EXPECT_EQ(runs.rfind("run,suite,group,case,", 0), 0u);
  EXPECT_NE(runs.find(",paper,pso,1,2,"), std::string::npos) << runs;  // repetition 1, seed 2
  EXPECT_NE(ReadFile(out / "settings.tex").find("\\toprule"), std::string::npos);
  // The manifest names the command that made the folder (the README's regenerate block quotes it).
  const nlohmann::json manifest = nlohmann::json::parse(ReadFile(out / "manifest.json"));
  EXPECT_NE(manifest.value("command", "").find("--suite " + suite.string()), std::string::npos) << manifest["command"];
  // Case C: both controllers undisturbed, observer off and on, and where the observer gain came from.
  const std::string c = ReadFile(out / "case_c.csv");
  EXPECT_EQ(std::count(c.begin(), c.end(), '\n'), 1 + 2 * 3) << c;
  for (const char* row : {"printed (eq. 24),\"no disturbance, off\",", "printed (eq. 24),off,", "printed (eq. 24),on,",
                          "\"best PSO for Case A, refined by LM\",on,"})
    EXPECT_NE(c.find(row), std::string::npos) << row << " in\n" << c;
  EXPECT_NE(c.find("rule c = 2 a3 max abs(q2')"), std::string::npos);
  // The job's wall time, which the README states beside the suite's.
  const std::string job = ReadFile(out / "job.csv");
  ASSERT_EQ(job.rfind("wall_s\n", 0), 0u) << job;
  EXPECT_GT(std::stod(job.substr(7)), 0.0) << job;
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
