// Shared helpers for the tests: the committed case files and the paper's printed solution.
#pragma once

#include <string>
#include <vector>

#include "core/case.h"
#include "core/problem.h"

namespace pendubench::testing {

inline std::string CasePath(const std::string& name) {
  return std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/" + name + ".toml";
}

inline Case LoadNamedCase(const std::string& name) { return LoadCase(CasePath(name)); }

// Case A's problem, built once per test binary (never destroyed: tests on other threads may hold it).
inline const SteeringProblem& CaseAProblem() {
  static const SteeringProblem* problem = new SteeringProblem(LoadNamedCase("case_a"));
  return *problem;
}

// Eq. 24 as the free parameters of the paper's layout (w, A1..A4, phi2..phi4).
inline std::vector<double> PaperThetaCaseA() { return {4.57, 3.81, 4.65, 3.84, 0.0, 4.16, 2.41, 5.71}; }

}  // namespace pendubench::testing
