// One conformance suite over every registered optimizer (value-parameterized on the registry's
// names, so backends registered later are picked up without editing this file). Each optimizer is
// checked through the Objective on the smooth test problems: it stays inside the bounds, it never
// spends more than one batch past its budget, the same seed gives the same Result at any thread
// count, it always sets a status and a message, a problem failing everywhere gives a status,
// unknown options are refused by name, and it solves a shifted sphere. Gradient-based methods must
// also reach eps0 on Case A from the paper's printed solution, verified by CVODES. An optimizer that
// needs the Pendubot steering problem (ConformanceSettings::steering_only) must refuse the generic
// problems, and its bounds, budget and determinism checks run on Case A instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "core/objective.h"
#include "core/parallel.h"
#include "core/problem.h"
#include "optimizers/optimizer.h"
#include "tests/core/test_cases.h"
#include "tests/optimizers/recording_problem.h"
#include "tests/optimizers/test_problems.h"

namespace pendubench {
namespace {

using testing::NanProblem;
using testing::RecordingProblem;
using testing::Rosenbrock;
using testing::ShiftedSphere;

// ---------------------------------------------------------------------------------------------
// Per-optimizer settings for this suite: the one place to tune a backend. Anything not listed
// runs with its defaults and kDefaultSettings.
struct ConformanceSettings {
  OptionMap options;                // applied in every check (e.g. a smaller population)
  long sphere_budget = 20000;       // cost allowed for the sphere check
  int sphere_dimension = 4;         // ShiftedSphere(n)
  double sphere_tolerance = 1e-10;  // verified ft the sphere check must reach (eps0 of the paper)
  std::string why;                  // the reason for any setting that differs from the defaults
  // Needs a capability the generic problems lack (shooting segments): they must be refused at set-up
  // (checked), and the bounds, budget and determinism checks run on Case A instead; the solving
  // check is GradientConformance's.
  bool steering_only = false;
};

const ConformanceSettings kDefaultSettings{};

const std::map<std::string, ConformanceSettings>& SettingsTable() {
  static const auto* table = new std::map<std::string, ConformanceSettings>{
      // Entries look like
      //   {"name", {{{"population_size", "10"}}, 20000, 4, 1e-10, "why this differs from the defaults"}},
      // Every other registered optimizer passes with the defaults (the pagmo methods and the
      // paper's PSO reach 1e-10 on ShiftedSphere(4) in 1100..3700 of the 20000 allowed).
      {"nlopt.gn_isres", {{}, 40000, 4, 1e-10, "ISRES's stochastic ranking converges slowly: 1e-10 at about 27000"}},
      {"nlopt.gn_isres.eq", {{}, 60000, 4, 1e-10, "as gn_isres, and the equality constraints slow it further"}},
      {"nlopt.gn_esch",
       {{},
        20000,
        4,
        1e-2,
        "ESCH with NLopt's default population reaches 1e-3 at 20000 and 1e-5 at 50000: it "
        "must make 3 decades of progress from the box (ft ~ 30), not reach eps0"}},
      {"ipopt.multiple_shooting",
       {{},
        20000,
        4,
        1e-10,
        "multiple shooting needs a problem that offers shooting segments "
        "(Problem::segments): it refuses the others at set-up",
        true}},
      {"ceres.lm.multiple_shooting",
       {{}, 20000, 4, 1e-10, "as ipopt.multiple_shooting: it refuses problems without shooting segments", true}},
  };
  return *table;
}

const ConformanceSettings& SettingsFor(const std::string& name) {
  const auto it = SettingsTable().find(name);
  return it == SettingsTable().end() ? kDefaultSettings : it->second;
}
// ---------------------------------------------------------------------------------------------

std::vector<std::string> AllNames() {
  std::vector<std::string> names;
  for (const OptimizerInfo& info : RegisteredOptimizers()) names.push_back(info.name);
  return names;
}

std::vector<std::string> GradientNames() {
  std::vector<std::string> names;
  for (const OptimizerInfo& info : RegisteredOptimizers())
    if (info.uses_gradient && info.local) names.push_back(info.name);  // those that take the start
  return names;
}

std::string TestName(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

struct Outcome {
  Result result;
  long max_batch_cost = 0;
};

Outcome Solve(const std::string& name, const Problem& problem, Budget budget, uint64_t seed,
              ThreadPool* pool = nullptr) {
  const std::unique_ptr<Optimizer> optimizer = MakeOptimizer(name, SettingsFor(name).options);
  Objective objective(problem, budget, pool);
  RunContext run;
  run.seed = seed;
  return {optimizer->Run(objective, run), optimizer->MaxBatchCost(problem.num_parameters())};
}

class Conformance : public ::testing::TestWithParam<std::string> {};

// A steering-only optimizer on a generic problem: a set-up error (thrown by the run contract, with a
// message), at no cost; never a run status.
void ExpectRefusesGenericProblem(const std::string& name, const Problem& problem) {
  const std::unique_ptr<Optimizer> optimizer = MakeOptimizer(name, SettingsFor(name).options);
  EXPECT_THROW(optimizer->CheckSetup(problem, Budget{1000, 0, 0}), OptionError);
  Objective objective(problem, Budget{1000, 0, 0});
  try {
    optimizer->Run(objective, RunContext{});
    ADD_FAILURE() << name << " ran on a problem it cannot take";
  } catch (const OptionError& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
  }
  EXPECT_EQ(objective.cost(), 0);
}

// (1) inside the bounds, (2) at most one batch past the budget, (4) a status and a message. The
// budget is no multiple of any population size, and no target is set: the budget must stop it.
TEST_P(Conformance, StaysInBoundsAndBudgetAndSetsStatus) {
  const Rosenbrock rosenbrock;
  if (SettingsFor(GetParam()).steering_only) {
    // RecordingProblem would hide the SteeringProblem: the final point and the counts are checked.
    ExpectRefusesGenericProblem(GetParam(), rosenbrock);
    Budget budget;
    budget.max_cost = 1037;
    const Outcome run = Solve(GetParam(), testing::CaseAProblem(), budget, 11);
    const Bounds box = testing::CaseAProblem().bounds();
    ASSERT_EQ(run.result.theta.size(), box.lower.size());
    for (size_t j = 0; j < box.lower.size(); ++j) {
      EXPECT_GE(run.result.theta[j], box.lower[j]) << j;
      EXPECT_LE(run.result.theta[j], box.upper[j]) << j;
    }
    EXPECT_LE(run.result.cost, budget.max_cost + run.max_batch_cost) << "MaxBatchCost " << run.max_batch_cost;
    EXPECT_NE(run.result.status, Status::kBackendError) << run.result.message;
    EXPECT_FALSE(run.result.message.empty());
    return;
  }
  const RecordingProblem problem(rosenbrock);
  Budget budget;
  budget.max_cost = 1037;
  const Outcome run = Solve(GetParam(), problem, budget, 11);
  EXPECT_GT(problem.points(), 0);
  EXPECT_EQ(problem.violations(), 0) << "first point outside the box: " << problem.first_violation();
  EXPECT_LE(run.result.cost, budget.max_cost + run.max_batch_cost) << "MaxBatchCost " << run.max_batch_cost;
  EXPECT_NE(run.result.status, Status::kBackendError) << run.result.message;
  EXPECT_FALSE(run.result.message.empty());
  EXPECT_FALSE(run.result.theta.empty());
}

// n = 3: every optimizer runs on a three-link chain (joint 2 passive, 16 parameters, 6 residuals and
// constraints) through the same interface, or refuses it at set-up with a reason and at no cost.
TEST_P(Conformance, RunsOrRefusesAThreeLinkChain) {
  static const SteeringProblem* chain = new SteeringProblem(testing::LoadNamedCase("three_link_passive_middle"));
  const std::unique_ptr<Optimizer> optimizer = MakeOptimizer(GetParam(), SettingsFor(GetParam()).options);
  Budget budget;
  budget.max_cost = 517;
  try {
    optimizer->CheckSetup(*chain, budget);
  } catch (const OptionError& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
    Objective objective(*chain, budget);
    EXPECT_THROW(optimizer->Run(objective, RunContext{}), OptionError);
    EXPECT_EQ(objective.cost(), 0);
    return;
  }
  const Outcome run = Solve(GetParam(), *chain, budget, 5);
  const Bounds box = chain->bounds();
  ASSERT_EQ(run.result.theta.size(), box.lower.size()) << run.result.message;
  for (size_t j = 0; j < box.lower.size(); ++j) {
    EXPECT_GE(run.result.theta[j], box.lower[j]) << j;
    EXPECT_LE(run.result.theta[j], box.upper[j]) << j;
  }
  EXPECT_LE(run.result.cost, budget.max_cost + run.max_batch_cost);
  EXPECT_NE(run.result.status, Status::kBackendError) << run.result.message;
  EXPECT_EQ(run.result.verified.q.size(), 3u);
  EXPECT_EQ(run.result.verified.ft, chain->Verify(run.result.theta).ft);
}

// (8) the start rule of the run contract, the same for every backend: a method that takes a start
// and is given none begins at DrawUniformStart(seed) (its first evaluated point for a local
// method); a start outside the box, of the wrong size, or given to a method that takes none is
// refused before any evaluation; the registry's `local` says the same as takes_start().
TEST_P(Conformance, FollowsTheStartRule) {
  const std::unique_ptr<Optimizer> optimizer = MakeOptimizer(GetParam(), SettingsFor(GetParam()).options);
  EXPECT_EQ(FindOptimizer(GetParam()).local, optimizer->takes_start());
  const Rosenbrock rosenbrock;
  const Problem& problem = SettingsFor(GetParam()).steering_only ? static_cast<const Problem&>(testing::CaseAProblem())
                                                                 : static_cast<const Problem&>(rosenbrock);
  const Bounds box = problem.bounds();
  std::vector<double> outside = box.lower;
  outside[0] = box.lower[0] - 1;
  for (const std::vector<double>& bad : {outside, std::vector<double>(problem.num_parameters() + 1, 0.0)}) {
    Objective objective(problem, Budget{100, 0, 0});
    RunContext run;
    run.start = bad;
    EXPECT_THROW(optimizer->Run(objective, run), std::invalid_argument);
    EXPECT_EQ(objective.cost(), 0);
  }
  if (!optimizer->takes_start()) {
    Objective objective(problem, Budget{100, 0, 0});
    RunContext run;
    run.start = box.lower;
    EXPECT_THROW(optimizer->Run(objective, run), std::invalid_argument);
    EXPECT_EQ(objective.cost(), 0);
  }
}

// (3) same seed, same Result, bit for bit, serial and on two threads.
TEST_P(Conformance, SameSeedGivesBitIdenticalResult) {
  const ShiftedSphere sphere(4, 0);  // eps0 0: a target that never stops the run early
  const Problem& problem = SettingsFor(GetParam()).steering_only ? static_cast<const Problem&>(testing::CaseAProblem())
                                                                 : static_cast<const Problem&>(sphere);
  Budget budget;
  budget.max_cost = 1500;
  const Result a = Solve(GetParam(), problem, budget, 5).result;
  const Result b = Solve(GetParam(), problem, budget, 5).result;
  ThreadPool pool(2);
  const Result c = Solve(GetParam(), problem, budget, 5, &pool).result;
  for (const Result* r : {&b, &c}) {
    EXPECT_EQ(r->status, a.status);
    EXPECT_EQ(r->theta, a.theta);  // exact: vector<double> equality
    EXPECT_EQ(r->ft, a.ft);
    EXPECT_EQ(r->rollouts, a.rollouts);
    EXPECT_EQ(r->derivative_rollouts, a.derivative_rollouts);
    EXPECT_EQ(r->cost, a.cost);
    EXPECT_EQ(r->message, a.message);
  }
}

// (3b) a different seed is a different run, exactly for the methods the registry does not mark
// seed_independent (a suite runs those once per instance: their repetitions would be copies).
// Case A for every method, so a local method's seeded starts lead to different places.
TEST_P(Conformance, SeedChangesTheRunUnlessDeclaredSeedIndependent) {
  Budget budget;
  budget.max_cost = 600;
  const Result a = Solve(GetParam(), testing::CaseAProblem(), budget, 5).result;
  const Result b = Solve(GetParam(), testing::CaseAProblem(), budget, 6).result;
  const bool same = a.theta == b.theta && a.cost == b.cost && a.ft == b.ft;
  EXPECT_EQ(same, FindOptimizer(GetParam()).seed_independent)
      << GetParam()
      << (same ? ": seeds 5 and 6 gave the same run but the registry does not say seed_independent"
               : ": the registry says seed_independent but seeds 5 and 6 differ");
}

// (5) failing everywhere: a status, no exception, no success.
TEST_P(Conformance, NanProblemYieldsStatus) {
  const NanProblem nan;
  if (SettingsFor(GetParam()).steering_only) {
    ExpectRefusesGenericProblem(GetParam(), nan);
    return;
  }
  Budget budget;
  budget.max_cost = 500;
  Result r;
  ASSERT_NO_THROW(r = Solve(GetParam(), nan, budget, 3).result);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.message.empty());
  EXPECT_NE(r.status, Status::kTargetReached);
  EXPECT_NE(r.status, Status::kConverged) << "a method must not claim convergence on failed evaluations";
  EXPECT_LE(r.cost, budget.max_cost + MakeOptimizer(GetParam(), SettingsFor(GetParam()).options)->MaxBatchCost(3));
}

// (6) an unknown option is refused, by name.
TEST_P(Conformance, RefusesUnknownOptionByName) {
  try {
    MakeOptimizer(GetParam(), {{"no_such_option", "1"}});
    FAIL() << "accepted an unknown option";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_option"), std::string::npos) << e.what();
  }
}

// (7) solves a smooth problem within its budget, verified.
TEST_P(Conformance, SolvesShiftedSphere) {
  const ConformanceSettings& s = SettingsFor(GetParam());
  const ShiftedSphere sphere(s.sphere_dimension, s.sphere_tolerance);
  if (s.steering_only) {  // solving is checked on Case A (GradientConformance)
    ExpectRefusesGenericProblem(GetParam(), sphere);
    return;
  }
  const RecordingProblem problem(sphere);
  Budget budget;
  budget.max_cost = s.sphere_budget;
  budget.target_ft = s.sphere_tolerance;
  const Outcome run = Solve(GetParam(), problem, budget, 1);
  RecordProperty("cost", std::to_string(run.result.cost));  // in the XML report (--gtest_output=xml)
  {
    std::ostringstream ft;
    ft << run.result.verified.ft;
    RecordProperty("verified_ft", ft.str());
  }
  EXPECT_EQ(problem.violations(), 0) << problem.first_violation();
  EXPECT_LE(run.result.verified.ft, s.sphere_tolerance)
      << run.result.BriefReport() << (s.why.empty() ? "" : "\nsetting: " + s.why);
  EXPECT_TRUE(run.result.success);
  EXPECT_EQ(run.result.status, Status::kTargetReached) << run.result.message;
  EXPECT_LE(run.result.cost, budget.max_cost + run.max_batch_cost);
}

INSTANTIATE_TEST_SUITE_P(Registered, Conformance, ::testing::ValuesIn(AllNames()), TestName);

// (9) gradient-based methods that take a start reach eps0 on Case A from the printed solution (eq. 24), verified by
// CVODES. CaseAStart below checks that this start is in reach of a plain local least-squares method.
class GradientConformance : public ::testing::TestWithParam<std::string> {};

TEST_P(GradientConformance, ReachesEps0OnCaseAFromPrintedSolution) {
  const SteeringProblem problem(testing::LoadNamedCase("case_a"));
  const std::unique_ptr<Optimizer> optimizer = MakeOptimizer(GetParam(), SettingsFor(GetParam()).options);
  Budget budget;
  budget.max_cost = 20000;
  budget.target_ft = problem.eps0();
  Objective objective(problem, budget);
  RunContext run;
  run.seed = 1;
  run.start = testing::PaperThetaCaseA();
  const Result r = optimizer->Run(objective, run);
  EXPECT_TRUE(r.success) << r.BriefReport();
  EXPECT_LE(r.verified.ft, problem.eps0()) << r.verified.integrator;
}

INSTANTIATE_TEST_SUITE_P(Registered, GradientConformance, ::testing::ValuesIn(GradientNames()), TestName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(GradientConformance);  // no gradient backend on some branches

// The premise of (8): the printed solution lies in the basin of a local least-squares method. A
// plain Levenberg-Marquardt on r(theta) (|r|^2 = ft, exact Jacobian), bounds by clamping, from
// eq. 24 reaches eps0 by CVODES and stays near the printed values.
TEST(CaseAStart, PrintedSolutionIsInReachOfLocalLeastSquares) {
  const SteeringProblem problem(testing::LoadNamedCase("case_a"));
  const int n = problem.num_parameters(), m = problem.num_residuals();
  const Bounds box = problem.bounds();
  std::vector<double> theta = testing::PaperThetaCaseA(), r(m), jac(m * n), trial(n), rt(m);
  ASSERT_TRUE(problem.Residuals(theta, r));
  auto sum_sq = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x * x;
    return s;
  };
  double ft = sum_sq(r), lambda = 1e-3;
  const double start_ft = ft;
  for (int it = 0; it < 100 && ft > 1e-3 * problem.eps0(); ++it) {
    ASSERT_TRUE(problem.Jacobian(theta, r, jac));
    // (J^T J + lambda diag) d = -J^T r, solved by Gaussian elimination (n = 8).
    for (int tries = 0; tries < 20; ++tries) {
      std::vector<double> a(n * n, 0.0), g(n, 0.0);
      for (int i = 0; i < n; ++i) {
        for (int k = 0; k < m; ++k) g[i] -= jac[k * n + i] * r[k];
        for (int j = 0; j < n; ++j)
          for (int k = 0; k < m; ++k) a[i * n + j] += jac[k * n + i] * jac[k * n + j];
        a[i * n + i] += lambda * (1 + a[i * n + i]);
      }
      for (int c = 0; c < n; ++c) {
        int p = c;
        for (int i = c + 1; i < n; ++i)
          if (std::abs(a[i * n + c]) > std::abs(a[p * n + c])) p = i;
        for (int j = 0; j < n; ++j) std::swap(a[c * n + j], a[p * n + j]);
        std::swap(g[c], g[p]);
        for (int i = c + 1; i < n; ++i) {
          const double f = a[i * n + c] / a[c * n + c];
          for (int j = c; j < n; ++j) a[i * n + j] -= f * a[c * n + j];
          g[i] -= f * g[c];
        }
      }
      for (int i = n - 1; i >= 0; --i) {
        for (int j = i + 1; j < n; ++j) g[i] -= a[i * n + j] * g[j];
        g[i] /= a[i * n + i];
      }
      for (int i = 0; i < n; ++i) trial[i] = std::clamp(theta[i] + g[i], box.lower[i], box.upper[i]);
      if (problem.Residuals(trial, rt) && sum_sq(rt) < ft) {
        theta = trial;
        r = rt;
        ft = sum_sq(rt);
        lambda = std::max(lambda / 10, 1e-12);
        break;
      }
      lambda *= 10;
    }
  }
  const TerminalReport verified = problem.Verify(theta);
  ASSERT_TRUE(verified.ok) << verified.message;
  EXPECT_LE(verified.ft, problem.eps0()) << "from ft " << start_ft;
  const std::vector<double> printed = testing::PaperThetaCaseA();
  for (int i = 0; i < n; ++i) EXPECT_NEAR(theta[i], printed[i], 0.5) << "parameter " << i;
}

}  // namespace
}  // namespace pendubench
