// NLopt adapters: what the conformance suite will ask of every optimizer, checked here for each
// NLopt algorithm, plus NLopt-specific behaviour (stop-reason mapping, the thread-local RNG, the
// dependent terminal condition dropped for SLSQP).
#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "core/problem.h"
#include "optimizers/optimizer.h"
#include "tests/core/test_cases.h"
#include "tests/optimizers/recording_problem.h"
#include "tests/optimizers/test_problems.h"

namespace pendubench {
namespace {

std::vector<std::string> NloptNames() {
  std::vector<std::string> names;
  for (const OptimizerInfo& info : RegisteredOptimizers())
    if (info.family == "nlopt") names.push_back(info.name);
  return names;
}

Result SolveNlopt(const std::string& name, const Problem& p, Budget budget, uint64_t seed = 7, OptionMap options = {},
                  std::optional<std::vector<double>> start = std::nullopt) {
  Objective objective(p, budget);
  RunContext run;
  run.seed = seed;
  run.start = std::move(start);
  return MakeOptimizer(name, options)->Run(objective, run);
}

TEST(Nlopt, RegistersEveryAlgorithmWithWhatItNeeds) {
  const std::vector<std::string> names = NloptNames();
  const std::set<std::string> got(names.begin(), names.end());
  const std::set<std::string> want{"nlopt.gn_direct_l",   "nlopt.gn_crs2_lm",   "nlopt.gn_isres",    "nlopt.gn_esch",
                                   "nlopt.g_mlsl_lds",    "nlopt.ln_bobyqa",    "nlopt.ln_sbplx",    "nlopt.ln_cobyla",
                                   "nlopt.ln_neldermead", "nlopt.ld_slsqp",     "nlopt.ld_mma",      "nlopt.ld_lbfgs",
                                   "nlopt.gn_isres.eq",   "nlopt.ln_cobyla.eq", "nlopt.ld_slsqp.eq", "nlopt.auglag.eq"};
  EXPECT_EQ(got, want);
  for (const std::string& name : names) {
    const OptimizerInfo& info = FindOptimizer(name);
    EXPECT_EQ(info.uses_constraints, name.ends_with(".eq")) << name;
    EXPECT_EQ(info.local, name.find(".l") != std::string::npos || name == "nlopt.auglag.eq") << name;
    const bool gradient = name.find(".ld_") != std::string::npos || name == "nlopt.auglag.eq";
    EXPECT_EQ(info.uses_gradient, gradient) << name;
  }
}

TEST(Nlopt, RefusesUnknownAndInvalidOptionsNamingThem) {
  for (const std::string& name : NloptNames()) {
    try {
      MakeOptimizer(name, {{"no_such_option", "1"}});
      ADD_FAILURE() << name << " accepted no_such_option";
    } catch (const OptionError& e) {
      EXPECT_NE(std::string(e.what()).find("no_such_option"), std::string::npos) << e.what();
    }
  }
  const std::vector<std::pair<std::string, OptionMap>> bad{
      {"nlopt.gn_crs2_lm", {{"population", "-1"}}},
      {"nlopt.ln_bobyqa", {{"initial_step", "2"}}},
      {"nlopt.ld_lbfgs", {{"xtol_rel", "-1e-3"}}},
      {"nlopt.ln_cobyla.eq", {{"constraint_tol", "0"}}},
      {"nlopt.g_mlsl_lds", {{"local_algorithm", "gn_direct"}}},
      {"nlopt.auglag.eq", {{"local_maxeval", "-5"}}},
      {"nlopt.ld_slsqp.eq", {{"objective", "effort"}}},
      {"nlopt.ld_slsqp.eq", {{"rank_tol", "1"}}},
      {"nlopt.ln_bobyqa", {{"population", "10"}}},  // not an option of BOBYQA
  };
  for (const auto& [name, options] : bad) {
    const std::string option = options.begin()->first;
    try {
      MakeOptimizer(name, options);
      ADD_FAILURE() << name << " accepted " << option << " = " << options.begin()->second;
    } catch (const OptionError& e) {
      EXPECT_NE(std::string(e.what()).find(option), std::string::npos) << e.what();
    }
  }
}

// In bounds, budget kept to one batch, deterministic for a seed, a status with NLopt's reason,
// and ShiftedSphere(4) solved to eps0. ESCH and constrained ISRES with NLopt's default population
// only get close in this budget (about 1e-5 and 1e-11 after 50000).
TEST(Nlopt, SolvesShiftedSphereInsideBoundsDeterministically) {
  const testing::ShiftedSphere sphere(4);
  const testing::RecordingProblem spy(sphere);
  const long budget = 30000;
  for (const std::string& name : NloptNames()) {
    const Result a = SolveNlopt(name, spy, Budget{budget, 0, sphere.eps0()});
    const Result b = SolveNlopt(name, spy, Budget{budget, 0, sphere.eps0()});
    EXPECT_EQ(a.theta, b.theta) << name;
    EXPECT_EQ(a.cost, b.cost) << name;
    EXPECT_LE(a.cost, budget + MakeOptimizer(name, {})->MaxBatchCost(4)) << name;
    EXPECT_FALSE(a.message.empty()) << name;
    EXPECT_FALSE(a.backend_reason.empty()) << name;
    if (name == "nlopt.gn_esch" || name == "nlopt.gn_isres.eq") {
      EXPECT_LT(a.ft, 1e-3) << name;
      EXPECT_EQ(a.status, Status::kBudgetExhausted) << name;
    } else {
      EXPECT_TRUE(a.success) << name << ": " << a.BriefReport();
      EXPECT_EQ(a.status, Status::kTargetReached) << name;
    }
  }
  EXPECT_EQ(spy.violations(), 0);
}

// A budget that is not a multiple of n + 1 and no target: every method is stopped by the budget
// (or converges before it) and overshoots by at most one Jacobian.
TEST(Nlopt, KeepsTheBudgetToOneBatch) {
  const testing::Rosenbrock rosenbrock;
  for (const std::string& name : NloptNames()) {
    const long budget = 37;
    const Result r = SolveNlopt(name, rosenbrock, Budget{budget, 0, 0});
    EXPECT_GE(r.cost, 1) << name;
    EXPECT_LE(r.cost, budget + MakeOptimizer(name, {})->MaxBatchCost(2)) << name;
    EXPECT_TRUE(r.status == Status::kBudgetExhausted || r.status == Status::kConverged || r.status == Status::kStalled)
        << name << ": " << ToString(r.status) << " " << r.message;
    if (!name.ends_with(".eq")) {
      EXPECT_EQ(r.status, Status::kBudgetExhausted) << name;
    }
  }
}

TEST(Nlopt, NanProblemGivesNumericalFailureNotACrash) {
  const testing::NanProblem nan;
  for (const std::string& name : NloptNames()) {
    const Result r = SolveNlopt(name, nan, Budget{300, 0, nan.eps0()});
    EXPECT_EQ(r.status, Status::kNumericalFailure) << name << ": " << r.message;
    EXPECT_FALSE(r.success) << name;
    EXPECT_LE(r.cost, 300 + 4) << name;
  }
}

// The conformance requirement for gradient methods, and the derivative-free locals that also make
// it, from the paper's printed solution (eq. 24, rounded to two decimals; ft there is 1.8e-4).
TEST(Nlopt, ReachesEps0OnCaseAFromThePrintedSolution) {
  const SteeringProblem problem(testing::LoadNamedCase("case_a"));
  for (const std::string name :
       {"nlopt.ld_slsqp", "nlopt.ld_mma", "nlopt.ld_lbfgs", "nlopt.ld_slsqp.eq", "nlopt.auglag.eq", "nlopt.ln_bobyqa",
        "nlopt.ln_sbplx", "nlopt.ln_neldermead", "nlopt.ln_cobyla.eq"}) {
    const Result r = SolveNlopt(name, problem, Budget{20000, 0, problem.eps0()}, 1, {}, testing::PaperThetaCaseA());
    EXPECT_TRUE(r.success) << name << ": " << r.BriefReport();
    EXPECT_EQ(r.status, Status::kTargetReached) << name;
    EXPECT_LE(r.verified.ft, 1e-10) << name;
  }
}

// On the Pendubot the four terminal conditions have rank 3 (angular momentum is conserved over one
// period of zero-mean torque): SLSQP needs the dependent one dropped.
TEST(Nlopt, SlsqpDropsTheDependentTerminalCondition) {
  const SteeringProblem problem(testing::LoadNamedCase("case_a"));
  const Budget budget{2000, 0, problem.eps0()};
  const Result dropped = SolveNlopt("nlopt.ld_slsqp.eq", problem, budget, 1, {}, testing::PaperThetaCaseA());
  EXPECT_NE(dropped.message.find("dependent constraints dropped: 3"), std::string::npos) << dropped.message;
  EXPECT_TRUE(dropped.success) << dropped.BriefReport();
  const Result all =
      SolveNlopt("nlopt.ld_slsqp.eq", problem, budget, 1, {{"rank_tol", "0"}}, testing::PaperThetaCaseA());
  EXPECT_FALSE(all.success) << all.BriefReport();
  EXPECT_GT(all.verified.ft, 1e-6);
  // Independent constraints (x = x* on the sphere) are all kept.
  const testing::ShiftedSphere sphere(4);
  const Result kept = SolveNlopt("nlopt.ld_slsqp.eq", sphere, Budget{2000, 0, sphere.eps0()});
  EXPECT_EQ(kept.message.find("dropped"), std::string::npos) << kept.message;
  EXPECT_TRUE(kept.success);
}

TEST(Nlopt, MapsNloptStopReasons) {
  const testing::ShiftedSphere sphere(4);
  // No target: BOBYQA's step test ends the run.
  const Result converged = SolveNlopt("nlopt.ln_bobyqa", sphere, Budget{5000, 0, 0});
  EXPECT_EQ(converged.status, Status::kConverged) << converged.message;
  EXPECT_EQ(converged.backend_reason, "XTOL_REACHED");
  EXPECT_EQ(converged.backend_code, 4);
  // A target: the Objective confirms it and the callback force-stops NLopt ...
  const Result target = SolveNlopt("nlopt.ln_bobyqa", sphere, Budget{5000, 0, 1e-8});
  EXPECT_EQ(target.status, Status::kTargetReached);
  EXPECT_EQ(target.backend_reason, "FORCED_STOP");
  // ... or, with the plain fast-figure stop, NLopt's stopval fires at the same point.
  Budget plain{5000, 0, 1e-8};
  plain.confirm_target = false;
  const Result stopval = SolveNlopt("nlopt.ln_bobyqa", sphere, plain);
  EXPECT_EQ(stopval.status, Status::kTargetReached);
  EXPECT_EQ(stopval.backend_reason, "STOPVAL_REACHED");
  EXPECT_EQ(stopval.theta, target.theta);
  EXPECT_EQ(stopval.cost, target.cost);
  // The budget as NLopt's maxeval.
  const Result budget = SolveNlopt("nlopt.gn_direct_l", sphere, Budget{100, 0, 0});
  EXPECT_EQ(budget.status, Status::kBudgetExhausted);
  EXPECT_EQ(budget.backend_reason, "MAXEVAL_REACHED");
  EXPECT_EQ(budget.cost, 100);
  // The budget reached before maxeval (SLSQP's gradient calls cost n + 1): force_stop from the callback.
  const Result forced = SolveNlopt("nlopt.ld_slsqp", testing::Rosenbrock(), Budget{37, 0, 0});
  EXPECT_EQ(forced.status, Status::kBudgetExhausted);
  EXPECT_EQ(forced.backend_reason, "FORCED_STOP");
  // ... and inside AUGLAG's subsolver, whatever NLopt returns after it.
  const Result sub = SolveNlopt("nlopt.auglag.eq", testing::Rosenbrock(), Budget{20, 0, 0});
  EXPECT_EQ(sub.status, Status::kBudgetExhausted) << sub.message;
}

// Set-up errors are thrown by the run contract before any evaluation, never a run status.
TEST(Nlopt, RefusesABadStartOrPopulationBeforeEvaluating) {
  const testing::ShiftedSphere sphere(4);
  auto refused = [&](const std::string& name, OptionMap options, std::optional<std::vector<double>> start) {
    Objective objective(sphere, Budget{100, 0, 0});
    RunContext run;
    run.start = std::move(start);
    try {
      MakeOptimizer(name, options)->Run(objective, run);
      ADD_FAILURE() << name << " accepted the run";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(objective.cost(), 0) << name;
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refused("nlopt.ln_bobyqa", {}, std::vector<double>{0, 0}).find("2 values given"), std::string::npos);
  const std::string outside = refused("nlopt.ld_lbfgs", {}, std::vector<double>{0, 0, 9, 0});
  EXPECT_NE(outside.find("x3 = 9 lies outside its bounds"), std::string::npos) << outside;
  EXPECT_NE(refused("nlopt.gn_crs2_lm", {{"population", "3"}}, std::nullopt).find("population"), std::string::npos);
  EXPECT_NE(refused("nlopt.gn_direct_l", {}, std::vector<double>{0, 0, 0, 0}).find("takes no start"),
            std::string::npos);
}

TEST(Nlopt, MlslWithAGradientSubsolverSolvesTheSphere) {
  const testing::ShiftedSphere sphere(4);
  const Result r =
      SolveNlopt("nlopt.g_mlsl_lds", sphere, Budget{5000, 0, sphere.eps0()}, 1, {{"local_algorithm", "ld_lbfgs"}});
  EXPECT_TRUE(r.success) << r.BriefReport();
  EXPECT_GT(r.derivative_rollouts, 0);
}

// nlopt::srand seeds a thread-local generator in NLopt 2.7: stochastic solves running at once on
// two threads give exactly what they give alone.
TEST(Nlopt, StochasticSolvesAreDeterministicAcrossThreads) {
  const testing::ShiftedSphere sphere(4);
  const Budget budget{1500, 0, 0};
  const std::vector<std::string> names{"nlopt.gn_isres", "nlopt.gn_crs2_lm", "nlopt.gn_esch"};
  const std::vector<uint64_t> seeds{1, 2, 3, 4};
  std::vector<std::vector<double>> alone;
  for (const std::string& name : names)
    for (uint64_t seed : seeds) alone.push_back(SolveNlopt(name, sphere, budget, seed).theta);
  EXPECT_NE(alone[0], alone[1]);  // the seed matters
  std::atomic<int> mismatches{0};
  auto worker = [&](int offset) {
    for (int repeat = 0; repeat < 3; ++repeat)
      for (size_t k = 0; k < alone.size(); ++k) {
        const size_t i = (k + offset) % alone.size();
        if (SolveNlopt(names[i / seeds.size()], sphere, budget, seeds[i % seeds.size()]).theta != alone[i])
          ++mismatches;
      }
  };
  std::thread t1(worker, 0), t2(worker, 5);
  t1.join();
  t2.join();
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
}  // namespace pendubench
