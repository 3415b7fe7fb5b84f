// A suite's instances resolved: the text and hash of their numbers, their JSON, and finding one by
// name (the shared loader of `simulate`, `solve` and `optimal --instance`).
#include "experiments/suite/instances.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include "tests/temp_dir.h"

namespace pendubench {
namespace {

const std::string kSmokeSuiteFile = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/suites/smoke.toml";

TEST(SuiteInstances, ResolvedTextHasEveryNumberInRoundTripForm) {
  const Suite s = LoadSuite(kSmokeSuiteFile);
  const Case& a = FindInstance(s, "case_a").problem_case;
  EXPECT_EQ(ResolvedText(a),
            "links=2\npassive=2\nmu=1.333,0.5;0.5,0.333\nlength_m=1,1\nstart_q=0,0\nstart_dq=0,0\ntarget_q=0.5,-1\n");
  EXPECT_EQ(ResolvedSha256(a), Sha256Hex(ResolvedText(a)));
  Case moved = a;
  moved.target_q[1] = std::nextafter(moved.target_q[1], 0.0);  // one ulp is another instance
  EXPECT_NE(ResolvedSha256(moved), ResolvedSha256(a));
}

TEST(SuiteInstances, JsonHoldsTheLoadersNumbers) {
  const Suite s = LoadSuite(kSmokeSuiteFile);
  const nlohmann::json all = InstancesJson(s);
  ASSERT_EQ(all.size(), s.instances.size());
  for (size_t i = 0; i < s.instances.size(); ++i) {
    const SuiteInstance& inst = s.instances[i];
    const nlohmann::json& j = all[i];
    EXPECT_EQ(j["name"], inst.problem_case.name);
    EXPECT_EQ(j["group"], inst.group);
    EXPECT_EQ(j["instance"], inst.instance);
    EXPECT_EQ(j["links"], 2);
    EXPECT_EQ(j["passive"], nlohmann::json::array({2}));
    EXPECT_EQ(j["target_q"].get<std::vector<double>>(), inst.problem_case.target_q);
    EXPECT_EQ(j["start_q"].get<std::vector<double>>(), inst.problem_case.start_q);
    EXPECT_EQ(j["start_dq"].get<std::vector<double>>(), inst.problem_case.start_dq);
    EXPECT_EQ(j["mu"][1][0].get<double>(), inst.problem_case.model.mu[1][0]);
    EXPECT_EQ(j["length_m"].size(), 2u);
    EXPECT_EQ(j["sha256"], ResolvedSha256(inst.problem_case));
  }
  EXPECT_EQ(all[2]["name"], "targets#1");
  EXPECT_EQ(all[2]["group"], "targets");
  EXPECT_NE(all[2]["sha256"], all[3]["sha256"]);  // two random targets
}

TEST(SuiteInstances, LoadCaseOrInstanceTakesACaseFileOrASuitesInstance) {
  const Suite s = LoadSuite(kSmokeSuiteFile);
  const Case c = LoadCaseOrInstance(kSmokeSuiteFile, "targets#2");
  EXPECT_EQ(c.name, "targets#2");
  EXPECT_EQ(c.target_q, FindInstance(s, "targets#2").problem_case.target_q);
  const std::string case_a = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/case_a.toml";
  EXPECT_EQ(LoadCaseOrInstance(case_a, "").name, "case_a");
}

TEST(SuiteInstances, AnUnknownNameListsTheSuitesNamesShortened) {
  try {
    LoadCaseOrInstance(kSmokeSuiteFile, "targets#9");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), kSmokeSuiteFile +
                                         ": --instance 'targets#9': no such instance; the suite has case_a, "
                                         "case_b, targets#1..#2");
  }
  const std::string case_a = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/case_a.toml";
  try {
    LoadCaseOrInstance(case_a, "targets#1");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--instance targets#1 needs a suite file: " + case_a, 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace pendubench
