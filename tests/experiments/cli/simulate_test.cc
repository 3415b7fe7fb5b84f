// The CLI as a user meets it: `simulate` on the committed cases, its JSON keys, and bad input
// turned into one line on stderr with exit code 2 and no output file: the rows of
// tests/corpus/cli/simulate.txt and every malformed case and solution file of the corpus.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "cli_run.h"
#include "core/format.h"
#include "experiments/suite/instances.h"
#include "experiments/suite/suite.h"

namespace {

using pendubench::testing::CliRun;
using pendubench::testing::CorpusEntry;
using pendubench::testing::Pendubench;

std::string CaseFile(const std::string& name) {
  return std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/" + name + ".toml";
}

TEST(CliSimulate, JsonReportHasTheDocumentedKeys) {
  const CliRun r =
      Pendubench("simulate " + CaseFile("case_a") + " --theta 4.57,3.81,4.65,3.84,0,4.16,2.41,5.71 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"q1", "q2", "dq1", "dq2", "E", "ft", "tf_s", "peak_torque_nm", "effort", "err_q1", "err_q2"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["integrator"], "dop853");
  EXPECT_NEAR(j["tf_s"].get<double>(), 2 * M_PI / 4.57, 1e-12);
  EXPECT_LT(std::abs(j["err_q2"].get<double>()), 0.05);
}

// Case C's [disturbance] and [observer] act in simulate: the closed loop, not Case A's replay.
TEST(CliSimulate, CaseCIsSimulatedInClosedLoopWithItsDisturbanceAndObserver) {
  const CliRun a = Pendubench("simulate " + CaseFile("case_a") + " --reference --json");
  const CliRun on = Pendubench("simulate " + CaseFile("case_c") + " --json");
  const CliRun off = Pendubench("simulate " + CaseFile("case_c") + " --observer off --json");
  const CliRun calm = Pendubench("simulate " + CaseFile("case_c") + " --observer off --no-disturbance --json");
  for (const CliRun* r : {&a, &on, &off, &calm}) ASSERT_EQ(r->exit_code, 0) << r->err;
  const auto ja = nlohmann::json::parse(a.out), jon = nlohmann::json::parse(on.out),
             joff = nlohmann::json::parse(off.out), jcalm = nlohmann::json::parse(calm.out);
  EXPECT_FALSE(ja.contains("closed_loop"));
  ASSERT_TRUE(jon.contains("closed_loop"));
  EXPECT_TRUE(jon["closed_loop"]["observer"].get<bool>());
  EXPECT_TRUE(jon["closed_loop"]["disturbance"].get<bool>());
  EXPECT_EQ(jon["closed_loop"]["horizon_s"].get<double>(), 3.0);  // the case's [simulation] horizon
  EXPECT_NE(jon["closed_loop"]["gain_from"].get<std::string>().find("rule"), std::string::npos);
  EXPECT_FALSE(joff["closed_loop"]["observer"].get<bool>());
  // The disturbance moves the arm off Case A's undisturbed path; without it the closed loop is
  // that path (one reference, the same arm) to the reference's tolerance.
  EXPECT_GT(std::abs(joff["q1"].get<double>() - ja["q1"].get<double>()), 1e-3);
  EXPECT_NEAR(jcalm["q1"].get<double>(), ja["q1"].get<double>(), 1e-8);
  EXPECT_NEAR(jcalm["q2"].get<double>(), ja["q2"].get<double>(), 1e-8);
  // The observer reduces the largest angle error after tf (results/paper/case_c.csv: 2.31 and 1.31 rad).
  const double e_on = jon["closed_loop"]["max_angle_error_after_tf"],
               e_off = joff["closed_loop"]["max_angle_error_after_tf"];
  EXPECT_LT(e_on, e_off);
  EXPECT_NEAR(e_off, 2.3111, 1e-4);
  EXPECT_NEAR(e_on, 1.3092, 1e-4);
  // Another arm has no observer: refused with the reason, exit code 2.
  const CliRun chain =
      Pendubench("simulate " + CaseFile("three_link_passive_middle") + " --observer on --theta-file " +
                 std::string(PENDUBENCH_SOURCE_DIR) + "/results/nlink/solutions/three_link_passive_middle.toml");
  EXPECT_EQ(chain.exit_code, 2);
  EXPECT_NE(chain.err.find("paper's arm's only"), std::string::npos) << chain.err;
}

// [mismatch]: the true arm differs from the nominal one the controller and observer were designed on.
TEST(CliSimulate, AModelMismatchMovesTheTrueArmAndIsRefusedOnAChain) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pendubench_mismatch_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ifstream in(CaseFile("case_c"));
  const std::string c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir / "mismatch.toml") << c << "\n[mismatch]\na1 = 0.05\na3 = -0.1\n";
  const std::string file = (dir / "mismatch.toml").string();
  const CliRun truth = Pendubench("simulate " + file + " --observer off --no-disturbance --json");
  const CliRun nominal = Pendubench("simulate " + file + " --observer off --no-disturbance --no-mismatch --json");
  ASSERT_EQ(truth.exit_code, 0) << truth.err;
  ASSERT_EQ(nominal.exit_code, 0) << nominal.err;
  const auto jt = nlohmann::json::parse(truth.out), jn = nlohmann::json::parse(nominal.out);
  EXPECT_EQ(jt["closed_loop"]["mismatch"], nlohmann::json({0.05, 0.0, -0.1}));
  EXPECT_TRUE(jn["closed_loop"]["mismatch"].is_null());
  EXPECT_GT(std::abs(jt["q1"].get<double>() - jn["q1"].get<double>()), 1e-4);  // the true arm ends elsewhere
  // Not positive definite, out of range, and on another arm: refused at load, naming the field.
  std::ofstream(dir / "singular.toml") << c << "\n[mismatch]\na3 = 0.99\na1 = -0.5\n";
  const CliRun singular = Pendubench("simulate " + (dir / "singular.toml").string());
  EXPECT_EQ(singular.exit_code, 2);
  EXPECT_NE(singular.err.find("mismatch.a3"), std::string::npos) << singular.err;
  std::ifstream chain_in(CaseFile("three_link_passive_middle"));
  const std::string chain((std::istreambuf_iterator<char>(chain_in)), std::istreambuf_iterator<char>());
  std::ofstream(dir / "chain.toml") << chain << "\n[mismatch]\na1 = 0.05\n";
  const CliRun refused = Pendubench("simulate " + (dir / "chain.toml").string());
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("mismatch"), std::string::npos) << refused.err;
  std::filesystem::remove_all(dir);
}

TEST(CliSimulate, ReferenceAndFastAgreeAndTrajectoryIsWritten) {
  const auto dir = std::filesystem::temp_directory_path() / ("pendubench_sim_" + std::to_string(::getpid()));
  const std::string csv = (dir / "traj.csv").string();
  const CliRun fast = Pendubench("simulate " + CaseFile("case_a") + " --json");
  const CliRun ref = Pendubench("simulate " + CaseFile("case_a") + " --json --reference --horizon 2 --out " + csv);
  ASSERT_EQ(fast.exit_code, 0) << fast.err;
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  const auto jf = nlohmann::json::parse(fast.out), jr = nlohmann::json::parse(ref.out);
  EXPECT_EQ(jr["integrator"], "cvodes");
  EXPECT_NEAR(jf["q1"].get<double>(), jr["q1"].get<double>(), 1e-8);
  EXPECT_NEAR(jf["dq2"].get<double>(), jr["dq2"].get<double>(), 1e-8);
  std::ifstream in(csv);
  std::string header, last, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t_s,q1,q2,dq1,dq2,tau1_nm", 0), 0u);
  int rows = 0;
  while (std::getline(in, line)) {
    last = line;
    ++rows;
  }
  EXPECT_GT(rows, 150);                // every 0.01 s over 2 s
  EXPECT_EQ(last.rfind("2,", 0), 0u);  // ends exactly at the horizon
  std::filesystem::remove_all(dir);
}

TEST(CliSimulate, BadInputExitsWithCode2AndWritesNothing) {
  const auto dir = std::filesystem::temp_directory_path() / ("pendubench_bad_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string out = (dir / "traj.csv").string();
  const std::string bad_case = (dir / "bad.toml").string();
  std::ofstream(bad_case) << "name = \"bad\"\nbogus = 1\n";
  struct Expect {
    std::string args, fragment;
  } cases[] = {
      {"simulate " + CaseFile("case_a") + " --theta 1,2,3 --out " + out, "expected 8 values"},
      {"simulate " + CaseFile("case_a") + " --theta 4.5,x,1,1,1,1,1,1 --out " + out, "not a finite number"},
      {"simulate " + bad_case + " --theta 1 --out " + out, "bogus"},
      {"simulate /no/such/case.toml --out " + out, "/no/such/case.toml"},
      {"simulate " + CaseFile("case_a") + " --theta-file /no/such/solution.toml --out " + out, "solution.toml"},
      {"solve " + CaseFile("case_a") + " --optimizer no_such_optimizer", "no_such_optimizer"},
      {"solve " + CaseFile("case_a") + " --set swarm_size=1", "swarm_size"},
  };
  for (const Expect& e : cases) {
    const CliRun r = Pendubench(e.args);
    EXPECT_EQ(r.exit_code, 2) << e.args << "\n" << r.err;
    EXPECT_NE(r.err.find(e.fragment), std::string::npos) << e.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << e.args;
  }
  std::filesystem::remove_all(dir);
}

TEST(CliSimulate, SolveWritesASolutionThatSimulateReplays) {
  const auto dir = std::filesystem::temp_directory_path() / ("pendubench_solve_" + std::to_string(::getpid()));
  const CliRun s = Pendubench("solve " + CaseFile("case_a") + " --seed 7 --budget 800 --json --out " + dir.string());
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto js = nlohmann::json::parse(s.out);
  for (const char* key : {"status", "theta", "verified", "rollouts", "derivative_rollouts", "wall_s"})
    EXPECT_TRUE(js.contains(key)) << key;
  EXPECT_TRUE(js["theta"].contains("phi1"));  // fixed parameters are listed too
  EXPECT_LE(js["rollouts"].get<long>(), 800 + 40);
  const CliRun r = Pendubench("simulate " + CaseFile("case_a") + " --reference --json --theta-file " +
                              (dir / "solution.toml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(r.out)["ft"].get<double>(), js["verified"]["ft"].get<double>());
  std::filesystem::remove_all(dir);
}

// A generated instance run by name is the same problem as its case written out: case_a with the
// instance's target in round-trip digits.
TEST(CliSimulate, ASuiteInstanceGivesTheReportOfItsCase) {
  const std::string suite_file = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/suites/comparison.toml";
  pendubench::Suite suite;
  try {
    suite = pendubench::LoadSuite(suite_file);
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).find("unknown optimizer") == std::string::npos) throw;
    GTEST_SKIP() << e.what();  // a build without one of the comparison's backends
  }
  const pendubench::Case& c = pendubench::FindInstance(suite, "targets#3").problem_case;
  std::ifstream in(CaseFile("case_a"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string target = "[target]\nq = [0.5, -1.0]";
  ASSERT_NE(text.find(target), std::string::npos);
  text.replace(text.find(target), target.size(),
               "[target]\nq = [" + pendubench::FormatNumber(c.target_q[0]) + ", " +
                   pendubench::FormatNumber(c.target_q[1]) + "]");
  const auto dir = std::filesystem::temp_directory_path() / ("pendubench_instance_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "targets3.toml") << text;
  for (const std::string mode : {" --json", " --json --reference", ""}) {
    const CliRun by_name = Pendubench("simulate " + suite_file + " --instance targets#3" + mode);
    const CliRun by_file = Pendubench("simulate " + (dir / "targets3.toml").string() + mode);
    ASSERT_EQ(by_name.exit_code, 0) << by_name.err;
    ASSERT_EQ(by_file.exit_code, 0) << by_file.err;
    if (mode.empty()) {  // the text names the case: only its first line differs
      EXPECT_EQ(by_name.out.substr(by_name.out.find('\n')), by_file.out.substr(by_file.out.find('\n')));
      EXPECT_NE(by_name.out.find("targets#3"), std::string::npos) << by_name.out;
      continue;
    }
    auto a = nlohmann::json::parse(by_name.out), b = nlohmann::json::parse(by_file.out);
    EXPECT_EQ(a["case"], "targets#3");
    a.erase("case");
    b.erase("case");
    EXPECT_EQ(a, b) << mode;
  }
  std::filesystem::remove_all(dir);
}

TEST(CliSimulate, AReportThatCannotBeWrittenIsAFailure) {
  const CliRun r = Pendubench("simulate " + CaseFile("case_a") + " > /dev/full");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("cannot write to standard output"), std::string::npos) << r.err;
}

class SimulateRefuses : public ::testing::TestWithParam<CorpusEntry> {};
TEST_P(SimulateRefuses, WithExitCodeAndMessage) { pendubench::testing::ExpectRefused(GetParam()); }
INSTANTIATE_TEST_SUITE_P(Flags, SimulateRefuses, ::testing::ValuesIn(pendubench::testing::CorpusRows("simulate")),
                         pendubench::testing::EntryName);
INSTANTIATE_TEST_SUITE_P(CaseFiles, SimulateRefuses,
                         ::testing::ValuesIn(pendubench::testing::CorpusFiles("case",
                                                                              "simulate {file} --out {tmp}/t.csv")),
                         pendubench::testing::EntryName);
INSTANTIATE_TEST_SUITE_P(SolutionFiles, SimulateRefuses,
                         ::testing::ValuesIn(pendubench::testing::CorpusFiles(
                             "solution",
                             "simulate {src}/experiments/cases/case_a.toml --theta-file {file} --out {tmp}/t.csv")),
                         pendubench::testing::EntryName);

}  // namespace
