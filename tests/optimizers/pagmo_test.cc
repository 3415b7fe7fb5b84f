// pagmo-specific behaviour: what the one-generation-per-evolve loop relies on (the memory flag),
// the option checks that keep pagmo from throwing, and the mapping of its exceptions.
#include <gtest/gtest.h>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/de1220.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include <string>

#include "core/objective.h"
#include "optimizers/optimizer.h"
#include "tests/optimizers/test_problems.h"

namespace pendubench {
namespace {

struct SphereUdp {
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    double s = 0;
    for (size_t i = 0; i < x.size(); ++i) s += (x[i] - 0.3 * i) * (x[i] - 0.3 * i);
    return {s};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(4, -5.0), pagmo::vector_double(4, 5.0)};
  }
};

// Evolves `generations` generations as one call and as that many gen = 1 calls of the same algorithm
// (the adapter's loop); returns whether the two final populations agree exactly.
template <class MakeAlgo>
bool StepwiseEqualsOneCall(MakeAlgo make, unsigned population_size, unsigned generations) {
  const pagmo::population start(pagmo::problem(SphereUdp{}), population_size, 42u);
  pagmo::algorithm whole(make(generations));
  const pagmo::population a = whole.evolve(start);
  pagmo::algorithm step(make(1u));
  pagmo::population b = start;
  for (unsigned g = 0; g < generations; ++g) b = step.evolve(b);
  return a.get_x() == b.get_x() && a.get_f() == b.get_f();
}

// With memory = true, calling evolve one generation at a time is the same run as one long call;
// without it, each call restarts the adaptation (so the flag is what makes the adapter's loop the
// algorithm). pagmo's cmaes, xnes, sade, de1220 and pso all have the flag.
TEST(PagmoMemory, CmaesStepwiseEqualsOneLongEvolveOnlyWithMemory) {
  auto with = [](bool memory) {
    return [memory](unsigned gen) { return pagmo::cmaes(gen, -1, -1, -1, -1, 0.5, 0, 0, memory, true, 7u); };
  };
  EXPECT_TRUE(StepwiseEqualsOneCall(with(true), 10, 30));
  EXPECT_FALSE(StepwiseEqualsOneCall(with(false), 10, 30));
}

TEST(PagmoMemory, XnesStepwiseEqualsOneLongEvolveOnlyWithMemory) {
  auto with = [](bool memory) {
    return [memory](unsigned gen) { return pagmo::xnes(gen, -1, -1, -1, -1, 0, 0, memory, true, 7u); };
  };
  EXPECT_TRUE(StepwiseEqualsOneCall(with(true), 10, 30));
  EXPECT_FALSE(StepwiseEqualsOneCall(with(false), 10, 30));
}

TEST(PagmoMemory, SadeAndDe1220StepwiseEqualOneLongEvolveWithMemory) {
  EXPECT_TRUE(StepwiseEqualsOneCall([](unsigned gen) { return pagmo::sade(gen, 2u, 1u, 0, 0, true, 7u); }, 10, 30));
  EXPECT_TRUE(StepwiseEqualsOneCall(
      [](unsigned gen) {
        return pagmo::de1220(gen, {2u, 3u, 7u, 10u, 13u, 14u, 15u, 16u}, 1u, 0, 0, true, 7u);
      },
      10, 30));
}

// pagmo 2.18's pso is the exception: its memory keeps only the velocities, and each call restarts
// the particles at their personal bests. That is why the adapter runs pso as one long evolve call
// (single_call) instead.
TEST(PagmoMemory, PsoStepwiseDiffersFromOneLongEvolveEvenWithMemory) {
  EXPECT_FALSE(StepwiseEqualsOneCall(
      [](unsigned gen) { return pagmo::pso(gen, 0.5, 2.8, 1.3, 1.0, 1u, 1u, 4u, true, 7u); }, 10, 30));
}

// DE keeps no state between generations: the population is all of it.
TEST(PagmoMemory, DeStepwiseEqualsOneLongEvolve) {
  EXPECT_TRUE(StepwiseEqualsOneCall([](unsigned gen) { return pagmo::de(gen, 0.8, 0.9, 2u, 0, 0, 7u); }, 10, 30));
}

std::string RefusalMessage(const std::string& name, const OptionMap& options) {
  try {
    MakeOptimizer(name, options);
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

// The smallest population pagmo accepts is the smallest we accept: one less is refused with a
// message naming the option and the minimum, and pagmo itself throws on it.
TEST(PagmoOptions, PopulationBelowPagmoMinimumIsRefusedAndWouldThrow) {
  struct Case {
    std::string name;
    unsigned minimum;    // ours: pagmo's stated minimum
    unsigned throws_at;  // the largest population pagmo throws on
    pagmo::algorithm algorithm;
  };
  const std::vector<Case> cases = {
      {"pagmo.cmaes", 5, 4, pagmo::algorithm(pagmo::cmaes(1u, -1, -1, -1, -1, 0.5, 0, 0, true, true, 1u))},
      // xnes says "needs at least 5" but only throws below 4; we keep its stated 5.
      {"pagmo.xnes", 5, 3, pagmo::algorithm(pagmo::xnes(1u, -1, -1, -1, -1, 0, 0, true, true, 1u))},
      {"pagmo.de", 5, 4, pagmo::algorithm(pagmo::de(1u, 0.8, 0.9, 2u, 0, 0, 1u))},
      {"pagmo.sade", 7, 6, pagmo::algorithm(pagmo::sade(1u, 2u, 1u, 0, 0, true, 1u))},
      {"pagmo.de1220", 7, 6, pagmo::algorithm(pagmo::de1220(1u, {2u, 3u}, 1u, 0, 0, true, 1u))},
  };
  for (const Case& c : cases) {
    const std::string msg = RefusalMessage(c.name, {{"population_size", std::to_string(c.minimum - 1)}});
    EXPECT_NE(msg.find("population_size"), std::string::npos) << c.name << ": " << msg;
    EXPECT_NE(msg.find(">= " + std::to_string(c.minimum)), std::string::npos) << c.name << ": " << msg;
    EXPECT_EQ(RefusalMessage(c.name, {{"population_size", std::to_string(c.minimum)}}), "") << c.name;
    pagmo::algorithm too_small = c.algorithm;
    EXPECT_ANY_THROW(too_small.evolve(pagmo::population(pagmo::problem(SphereUdp{}), c.throws_at, 1u))) << c.name;
    pagmo::algorithm enough = c.algorithm;
    EXPECT_NO_THROW(enough.evolve(pagmo::population(pagmo::problem(SphereUdp{}), c.minimum, 1u))) << c.name;
  }
}

TEST(PagmoOptions, RangesAreCheckedBeforePagmoSeesThem) {
  EXPECT_NE(RefusalMessage("pagmo.pso", {{"omega", "1.5"}}).find("'omega' must be in [0, 1]"), std::string::npos);
  EXPECT_NE(RefusalMessage("pagmo.pso", {{"eta1", "4.5"}}).find("'eta1'"), std::string::npos);
  EXPECT_NE(RefusalMessage("pagmo.pso", {{"max_vel", "0"}}).find("'max_vel'"), std::string::npos);
  EXPECT_NE(RefusalMessage("pagmo.de", {{"variant", "11"}}).find("'variant' must be in 1..10"), std::string::npos);
  EXPECT_NE(RefusalMessage("pagmo.cmaes", {{"cc", "2"}}).find("'cc'"), std::string::npos);
  EXPECT_NE(RefusalMessage("pagmo.xnes", {{"sigma0", "0"}}).find("'sigma0'"), std::string::npos);
  EXPECT_NE(RefusalMessage("pagmo.sade", {{"variant_adptv", "3"}}).find("'variant_adptv'"), std::string::npos);
  const std::string bad_list = RefusalMessage("pagmo.de1220", {{"allowed_variants", "2,19"}});
  EXPECT_NE(bad_list.find("'allowed_variants'"), std::string::npos) << bad_list;
  EXPECT_NE(bad_list.find("1..18"), std::string::npos) << bad_list;
  EXPECT_EQ(RefusalMessage("pagmo.de1220", {{"allowed_variants", "2,18"}}), "");
}

// pagmo.pso is pagmo's inertia-weight PSO with the paper's coefficients (eq. 23) by default.
TEST(PagmoOptions, PsoDefaultsAreThePapersCoefficients) {
  const OptimizerInfo& info = FindOptimizer("pagmo.pso");
  std::map<std::string, std::string> defaults;
  for (const OptionDoc& d : info.options) defaults[d.name] = d.default_value;
  EXPECT_EQ(defaults["omega"], "0.5");
  EXPECT_EQ(defaults["eta1"], "2.8");
  EXPECT_EQ(defaults["eta2"], "1.3");
  EXPECT_EQ(defaults["variant"], "1");      // inertia weight, r1 and r2 per dimension
  EXPECT_EQ(defaults["neighb_type"], "1");  // gbest: the paper's g
}

TEST(PagmoAdapter, MaxBatchCostIsThePopulation) {
  EXPECT_EQ(MakeOptimizer("pagmo.de", {{"population_size", "13"}})->MaxBatchCost(4), 13);
  EXPECT_EQ(MakeOptimizer("pagmo.pso", {})->MaxBatchCost(8), 40);
}

// ft = 1 everywhere: nothing ever improves.
class ConstantProblem final : public testing::LeastSquaresTestProblem {
 public:
  ConstantProblem() : LeastSquaresTestProblem("constant", {-1, -1}, {1, 1}, {0, 0}, 1e-10) {}
  int num_residuals() const override { return 1; }
  bool Residuals(std::span<const double>, std::span<double> r) const override {
    r[0] = 1;
    return true;
  }

 private:
  void ResidualJacobian(std::span<const double>, std::span<double> j) const override { j[0] = j[1] = 0; }
};

// The generation limit and the stall limit stop a run as stalled, after exactly that many generations.
TEST(PagmoAdapter, GenerationAndStallLimitsGiveStalled) {
  const testing::ShiftedSphere sphere(4, 0);
  Budget budget;
  budget.max_cost = 100000;
  Objective objective(sphere, budget);
  const Result r =
      MakeOptimizer("pagmo.de", {{"population_size", "10"}, {"max_generations", "7"}})->Run(objective, RunContext{});
  EXPECT_EQ(r.status, Status::kStalled);
  EXPECT_EQ(r.rollouts, 10 + 7 * 10);  // the initial population, then one population per generation

  const ConstantProblem flat;
  Objective flat_objective(flat, budget);
  const Result s = MakeOptimizer("pagmo.cmaes", {{"population_size", "10"}, {"stall_generations", "3"}})
                       ->Run(flat_objective, RunContext{});
  EXPECT_EQ(s.status, Status::kStalled) << s.message;
  EXPECT_EQ(s.message, "no improvement in 3 generations");
  EXPECT_EQ(s.rollouts, 10 + 3 * 10);
}

// The same limits in pso's single evolve call, counted in evaluations.
TEST(PagmoAdapter, PsoSingleCallHonoursGenerationAndStallLimits) {
  const testing::ShiftedSphere sphere(4, 0);
  Budget budget;
  budget.max_cost = 100000;
  Objective objective(sphere, budget);
  const Result r =
      MakeOptimizer("pagmo.pso", {{"population_size", "10"}, {"max_generations", "7"}})->Run(objective, RunContext{});
  EXPECT_EQ(r.status, Status::kStalled);
  EXPECT_EQ(r.message, "generation limit reached");
  EXPECT_EQ(r.rollouts, 10 + 7 * 10);

  const ConstantProblem flat;
  Objective flat_objective(flat, budget);
  const Result s = MakeOptimizer("pagmo.pso", {{"population_size", "10"}, {"stall_generations", "3"}})
                       ->Run(flat_objective, RunContext{});
  EXPECT_EQ(s.status, Status::kStalled) << s.message;
  EXPECT_EQ(s.message, "no improvement in 3 generations");
  EXPECT_EQ(s.rollouts, 10 + 3 * 10);

  Budget small;
  small.max_cost = 55;  // stops inside a generation: no overshoot at all in single-call mode
  Objective small_objective(sphere, small);
  const Result t = MakeOptimizer("pagmo.pso", {{"population_size", "10"}})->Run(small_objective, RunContext{});
  EXPECT_EQ(t.status, Status::kBudgetExhausted);
  EXPECT_EQ(t.rollouts, 55);
}

// A pagmo exception inside a run is a backend_error with pagmo's message, not a crash.
class InvertedBox final : public testing::LeastSquaresTestProblem {
 public:
  InvertedBox() : LeastSquaresTestProblem("inverted", {1, 1}, {-1, -1}, {0, 0}, 1e-10) {}
  int num_residuals() const override { return 2; }
  bool Residuals(std::span<const double> x, std::span<double> r) const override {
    r[0] = x[0];
    r[1] = x[1];
    return true;
  }

 private:
  void ResidualJacobian(std::span<const double>, std::span<double> j) const override {
    j[0] = 1, j[1] = 0, j[2] = 0, j[3] = 1;
  }
};

TEST(PagmoAdapter, PagmoExceptionBecomesBackendError) {
  const InvertedBox problem;
  Objective objective(problem, Budget{1000, 0, 0});
  Result r;
  ASSERT_NO_THROW(r = MakeOptimizer("pagmo.cmaes", {})->Run(objective, RunContext{}));
  EXPECT_EQ(r.status, Status::kBackendError);
  EXPECT_NE(r.message.find("pagmo.cmaes: pagmo: "), std::string::npos) << r.message;
  EXPECT_EQ(r.rollouts, 0);
}

}  // namespace
}  // namespace pendubench
