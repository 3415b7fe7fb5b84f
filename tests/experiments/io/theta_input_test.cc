#include "experiments/io/theta_input.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "../../core/test_cases.h"
#include "core/case.h"
#include "tests/temp_dir.h"

namespace pendubench {
namespace {

namespace fs = std::filesystem;

using testing::TempDir;

TEST(ReadSolutionTheta, RefusesWithTheFileAndTheKey) {
  const Case c = testing::LoadNamedCase("case_a");
  const TempDir dir;
  const std::string full = "w = 4.57\nA1 = 1\nA2 = 1\nA3 = 1\nA4 = 1\nphi2 = 1\nphi3 = 1\nphi4 = 1\n";
  const struct {
    std::string text, fragment;
  } cases[] = {
      {"x = 1\n", ": theta: missing; required: a table"},
      {"[theta]\n" + full + "psi = 1\n", ": theta.psi: unknown key; allowed: w, A1"},
      {"[theta]\nw = 4.57\n", ": theta.A1: missing; required: a number (a free parameter)"},
      {"[theta]\n" + full + "phi1 = 0.5\n", ": theta: parameter 'phi1' is fixed"},
      {"[theta]\n" + full.substr(0, full.size() - 9) + "phi4 = \"x\"\n",
       ": theta.phi4: must be a finite number, got string"},
      {"[theta]\n" + full.substr(0, full.size() - 9) + "phi4 = nan\n",
       ": theta.phi4: must be a finite number, got nan"},
      {"[theta\n", "s.toml:1:"},
  };
  for (const auto& e : cases) {
    const std::string path = dir.Write("s.toml", e.text);
    try {
      ReadSolutionTheta(path, c.layout);
      ADD_FAILURE() << "accepted:\n" << e.text;
    } catch (const InputError& err) {
      const std::string m = err.what();
      EXPECT_EQ(m.rfind(path, 0), 0u) << m;
      EXPECT_NE(m.find(e.fragment), std::string::npos) << m;
    }
  }
}

TEST(ParseThetaList, NamesTheFlag) {
  const Case c = testing::LoadNamedCase("case_a");
  EXPECT_EQ(ParseThetaList("4.57, 3.81,4.65,3.84,0,4.16,2.41,5.71", c.layout)[1], 3.81);
  try {
    ParseThetaList("1,2", c.layout, "--start");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--start: expected 8 values (w,A1,A2,A3,A4,phi2,phi3,phi4), got 2", 0), 0u)
        << e.what();
  }
}

TEST(CheckThetaInBounds, NamesTheParameterAndItsBounds) {
  const Case c = testing::LoadNamedCase("case_a");
  EXPECT_NO_THROW(
      CheckThetaInBounds(std::vector<double>{2, -10, 10, 0, 0, 0, 6.283185307179586, 1}, c.layout, "--theta"));
  try {
    CheckThetaInBounds(std::vector<double>{4.57, 1, 1, 1, 1, 1, 1, -0.5}, c.layout, "--theta");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--theta: phi4 must lie in its bounds [0, 6.283185307179586], got -0.5");
  }
}

}  // namespace
}  // namespace pendubench
