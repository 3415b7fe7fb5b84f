// Every run depends on its seed alone: every registered optimizer runs on a random-target Case A
// (the comparison's kind of instance) and on a three-link chain twice serially, the second time
// with the heap's free lists and alignment changed, and once with a two-thread pool; the Results
// must agree in everything but timing. The heap matters because a library's arithmetic can depend
// on where its arrays lie: ATLAS's dnrm2 and dasum, which Ipopt calls for its norms, summed in an
// order set by 32-byte alignment, and one run of results/portfolio/targets came out differently in
// results/comparison/all (ipopt_common.cc). The BLAS check below tests that directly.
#include <gtest/gtest.h>

#include <bit>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/objective.h"
#include "core/parallel.h"
#include "core/problem.h"
#include "experiments/suite/suite.h"
#include "optimizers/optimizer.h"
#include "tests/core/test_cases.h"
#include "tests/temp_dir.h"

extern "C" {
double dnrm2_(const int* n, const double* x, const int* incx);
double dasum_(const int* n, const double* x, const int* incx);
double ddot_(const int* n, const double* x, const int* incx, const double* y, const int* incy);
}

// Its own namespace: the unity build puts this file in one translation unit with the other tests.
namespace pendubench::determinism {
namespace {

constexpr long kBudget = 600;  // rollout cost per run: a few local iterations, a few generations

std::vector<std::string> AllNames() {
  std::vector<std::string> names;
  for (const OptimizerInfo& o : RegisteredOptimizers()) names.push_back(o.name);
  return names;
}

std::string TestName(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

// Instance 3 of a random tip-target generator on Case A, as a suite builds it.
const SteeringProblem& RandomTargetCaseA() {
  static const SteeringProblem* problem = [] {
    // A folder of this process's own: ctest runs the tests of this file side by side.
    const testing::TempDir dir;
    const std::filesystem::path path = dir / "determinism_suite.toml";
    std::ofstream(path) << "name = \"determinism\"\nrepetitions = 1\n[budget]\nmax_cost = 600\n"
                        << "[[generators]]\nkind = \"random_target\"\nname = \"targets\"\nbase = \""
                        << testing::CasePath("case_a") << "\"\ninstances = 4\nseed = 2019\ntarget = \"tip\"\n"
                        << "elbow = \"random\"\n[[optimizers]]\nname = \"pso\"\n";
    const Suite suite = LoadSuite(path.string());
    return new SteeringProblem(suite.instances.at(3).problem_case);
  }();
  return *problem;
}

const SteeringProblem& ThreeLinkChain() {
  static const SteeringProblem* chain = new SteeringProblem(testing::LoadNamedCase("three_link_passive_middle"));
  return *chain;
}

// Blocks of odd sizes held while a run goes on, and some freed again: later allocations come from
// other places and at other 32- and 64-byte alignments than in a run before.
class HeapShift {
 public:
  HeapShift() {
    for (size_t k = 0; k < 64; ++k) blocks_.emplace_back(new char[16 * (k % 7) + 24 + 8 * k]);
    for (size_t k = 0; k < blocks_.size(); k += 3) blocks_[k].reset();
  }

 private:
  std::vector<std::unique_ptr<char[]>> blocks_;
};

Result Solve(const std::string& name, const Problem& problem, ThreadPool* pool) {
  const std::unique_ptr<Optimizer> optimizer = MakeOptimizer(name, {});
  Budget budget;
  budget.max_cost = kBudget;
  budget.target_ft = problem.eps0();  // the confirmed-target stop takes part, as in a suite
  Objective objective(problem, budget, pool);
  RunContext run;
  run.seed = 15910834487954770339ull;
  return optimizer->Run(objective, run);
}

uint64_t Bits(double v) { return std::bit_cast<uint64_t>(v); }

std::vector<uint64_t> Bits(const std::vector<double>& v) {
  std::vector<uint64_t> b;
  for (double x : v) b.push_back(Bits(x));
  return b;
}

// Everything but wall_s and cpu_s, doubles bit for bit (NaN equals NaN).
void ExpectSameResult(const Result& a, const Result& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(Bits(a.theta), Bits(b.theta));
  EXPECT_EQ(Bits(a.ft), Bits(b.ft));
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.marginal, b.marginal);
  EXPECT_EQ(a.rollouts, b.rollouts);
  EXPECT_EQ(a.derivative_rollouts, b.derivative_rollouts);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.backend_code, b.backend_code);
  EXPECT_EQ(a.backend_reason, b.backend_reason);
  const TerminalReport &u = a.verified, &v = b.verified;
  EXPECT_EQ(u.ok, v.ok);
  EXPECT_EQ(u.message, v.message);
  EXPECT_EQ(u.integrator, v.integrator);
  EXPECT_EQ(Bits(u.q), Bits(v.q));
  EXPECT_EQ(Bits(u.dq), Bits(v.dq));
  EXPECT_EQ(Bits(u.err_q), Bits(v.err_q));
  for (auto [x, y] : {std::pair{u.energy, v.energy},
                      {u.ft, v.ft},
                      {u.ft_check, v.ft_check},
                      {u.tf_s, v.tf_s},
                      {u.peak_torque_nm, v.peak_torque_nm},
                      {u.effort, v.effort}})
    EXPECT_EQ(Bits(x), Bits(y));
}

// Serial twice (the second on a shifted heap), then on a two-thread pool (serial-only optimizers
// too: the Objective's batches are what the pool changes). A problem the optimizer refuses at
// set-up is not a run.
void ExpectSeedAlone(const std::string& name, const Problem& problem) {
  try {
    MakeOptimizer(name, {})->CheckSetup(problem, Budget{kBudget, 0, problem.eps0()});
  } catch (const OptionError&) {
    GTEST_SKIP() << name << " does not take this problem";
  }
  const Result first = Solve(name, problem, nullptr);
  EXPECT_GT(first.cost, 0) << first.message;
  {
    const HeapShift shift;
    ExpectSameResult(first, Solve(name, problem, nullptr), "serial again, heap shifted");
  }
  ThreadPool pool(2);
  ExpectSameResult(first, Solve(name, problem, &pool), "two threads");
}

class Determinism : public ::testing::TestWithParam<std::string> {};

TEST_P(Determinism, RandomTargetCaseA) { ExpectSeedAlone(GetParam(), RandomTargetCaseA()); }

TEST_P(Determinism, ThreeLinkChain) { ExpectSeedAlone(GetParam(), ThreeLinkChain()); }

INSTANTIATE_TEST_SUITE_P(Registered, Determinism, ::testing::ValuesIn(AllNames()), TestName);

// The reductions Ipopt calls, as the process binds them, give the same bits wherever the array
// lies (every 8-byte offset in a 64-byte line). ATLAS's dasum differs at 8-byte offsets, its dnrm2
// at 16-byte ones for a few vectors in ten thousand: hence many seeded vectors.
TEST(BlasReductions, DoNotDependOnAlignment) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const int one = 1;
  const char* names[3] = {"dnrm2", "dasum", "ddot"};
  int differing[3] = {0, 0, 0};
  for (int trial = 0; trial < 400; ++trial) {
    for (int n = 1; n <= 40; ++n) {
      std::vector<double> x(n), y(n);
      for (int i = 0; i < n; ++i) {
        x[i] = u(rng) * std::exp(3 * u(rng));
        y[i] = u(rng);
      }
      std::vector<double> store(2 * n + 16);
      const auto base = reinterpret_cast<uintptr_t>(store.data());
      const size_t first = ((64 - base % 64) % 64) / sizeof(double);  // store[first] is 64-byte aligned
      uint64_t ref[3] = {0, 0, 0};
      for (size_t shift = 0; shift < 8; ++shift) {
        double* a = store.data() + first + shift;
        std::memcpy(a, x.data(), n * sizeof(double));
        double* b = a + n;  // y right behind x: its alignment moves with it
        std::memcpy(b, y.data(), n * sizeof(double));
        const uint64_t got[3] = {Bits(dnrm2_(&n, a, &one)), Bits(dasum_(&n, a, &one)),
                                 Bits(ddot_(&n, a, &one, b, &one))};
        for (int k = 0; k < 3; ++k) {
          if (shift == 0) ref[k] = got[k];
          differing[k] += got[k] != ref[k];
        }
      }
    }
  }
  for (int k = 0; k < 3; ++k) EXPECT_EQ(differing[k], 0) << names[k] << ": results that moved with the address";
}

}  // namespace
}  // namespace pendubench::determinism
