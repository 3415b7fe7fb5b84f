// Shared helpers for the tests: the committed case files and the paper's printed solution.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "core/case.h"
#include "core/fidelity.h"
#include "core/problem.h"
#include "core/rollout.h"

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

// Case A as an automatic case whose fast model runs at 10 steps: there the paper's solution region
// is badly integrated, so a point the coarse model calls a target is one the reference rejects.
inline SteeringProblem CoarseCaseA() {
  Case c = LoadNamedCase("case_a");
  c.integrator.steps = 0;
  FidelityChoice coarse;
  coarse.steps = 10;
  return SteeringProblem(c, BestSimdPath(), coarse);
}

// x = (q_1..q_n, q_1'..q_n') of a report.
inline std::vector<double> StateOf(const TerminalReport& r) {
  std::vector<double> x(r.q);
  x.insert(x.end(), r.dq.begin(), r.dq.end());
  return x;
}

// x(tf) by the problem's fast integrator; NaN entries where it fails.
inline std::vector<double> TerminalOf(const SteeringProblem& p, std::span<const double> theta) {
  std::vector<double> x(p.state_size());
  if (!p.Terminal(theta, x)) std::fill(x.begin(), x.end(), std::nan(""));
  return x;
}

// The largest componentwise difference (infinity for sizes that differ).
inline double MaxDiff(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return INFINITY;
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// The case's start state for a chain of N links.
template <int N>
ChainState<double, N> StartState(const Case& c) {
  ChainState<double, N> x;
  for (int j = 0; j < N; ++j) {
    x.q[j] = c.start_q[j];
    x.dq[j] = c.start_dq[j];
  }
  return x;
}

template <int N>
std::vector<double> Flat(const ChainState<double, N>& x) {
  std::vector<double> v(x.q.begin(), x.q.end());
  v.insert(v.end(), x.dq.begin(), x.dq.end());
  return v;
}

// x(tf) of a two-link case by Scheme at `steps` steps (its own grid), theta in the case's layout.
template <typename Scheme>
std::vector<double> TwoLinkRollout(const Case& c, int steps, std::span<const double> theta) {
  const ChainModel<2> model(c.model);
  const TimeGrid grid(Scheme{}, steps, c.layout.harmonics());
  return Flat<2>(ChainRolloutSteps<Scheme>(model, grid, c.layout.ExpandJoints(theta.data()), StartState<2>(c), 0, steps,
                                           [](int, double, const auto&, const auto&) {}));
}

// Eq. 24 as the free parameters of the paper's layout (w, A1..A4, phi2..phi4).
inline std::vector<double> PaperThetaCaseA() { return {4.57, 3.81, 4.65, 3.84, 0.0, 4.16, 2.41, 5.71}; }

}  // namespace pendubench::testing
