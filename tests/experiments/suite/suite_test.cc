// Suite files: the smoke suite loads as written, generators are seeded and valid, the run list and
// shards are deterministic, and bad files are refused naming the file and the key.
#include "experiments/suite/suite.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "core/fidelity.h"
#include "core/problem.h"
#include "experiments/suite/instances.h"
#include "experiments/suite/runner.h"

namespace pendubench {
namespace {

namespace fs = std::filesystem;

std::string SuitePath(const std::string& name) {
  return std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/suites/" + name + ".toml";
}

// A suite file next to the committed ones' case files: [[cases]] paths resolve the same way.
class SuiteFile {
 public:
  explicit SuiteFile(const std::string& body) {
    dir_ = fs::temp_directory_path() /
           ("pendubench_suite_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::create_directories(dir_);
    path_ = (dir_ / "suite.toml").string();
    std::ofstream(path_) << body;
  }
  ~SuiteFile() { fs::remove_all(dir_); }
  const std::string& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path dir_;
  std::string path_;
};

std::string Header() {
  return "name = \"t\"\n[budget]\nmax_cost = 100\n[[cases]]\nfile = \"" + std::string(PENDUBENCH_SOURCE_DIR) +
         "/experiments/cases/case_a.toml\"\n";
}

std::string ErrorOf(const std::string& body) {
  const SuiteFile f(body);
  try {
    LoadSuite(f.path());
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(f.path() + ": ", 0), 0u) << m;  // names the file first
    return m;
  }
  ADD_FAILURE() << "accepted:\n" << body;
  return "";
}

// Every committed suite file (and so every case file it names) loads: a study is never found broken
// only when it is run.
TEST(Suite, EveryCommittedSuiteLoads) {
  int suites = 0;
  for (const auto& e :
       std::filesystem::recursive_directory_iterator(std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/suites")) {
    if (e.path().extension() != ".toml") continue;
    ++suites;
    EXPECT_NO_THROW(LoadSuite(e.path().string())) << e.path();
  }
  EXPECT_GE(suites, 13);
}

TEST(Suite, SmokeLoads) {
  const Suite s = LoadSuite(SuitePath("smoke"));
  EXPECT_EQ(s.name, "smoke");
  ASSERT_EQ(s.instances.size(), 4u);
  EXPECT_EQ(s.instances[0].problem_case.name, "case_a");
  EXPECT_EQ(s.instances[2].problem_case.name, "targets#1");
  EXPECT_EQ(s.instances[3].instance, 2);
  EXPECT_EQ(s.instances[3].group, "targets");
  ASSERT_EQ(s.variants.size(), 2u);
  EXPECT_EQ(s.variants[1].options.at("boundary"), "reflect");
  EXPECT_EQ(s.variants[1].options.at("velocity_limit"), "0.2");
  EXPECT_EQ(s.repetitions, 2);
  EXPECT_EQ(s.max_cost, 800);
  EXPECT_EQ(s.case_files.size(), 2u);
  EXPECT_EQ(s.case_files.count("../cases/case_a.toml"), 1u);
  ASSERT_TRUE(s.eps0.has_value());
  for (const SuiteInstance& i : s.instances) EXPECT_EQ(i.problem_case.eps0, *s.eps0);
  // Default targets: the decades from 1e2 down, then eps0.
  EXPECT_EQ(s.targets.front(), 1e2);
  EXPECT_EQ(s.targets.back(), *s.eps0);
  EXPECT_EQ(s.targets.size(), 6u);  // 1e2, 1e1, 1, 1e-1, 1e-2, 2e-3
  EXPECT_EQ(s.sha256.size(), 64u);
}

TEST(Suite, RandomTipTargetsAreReachedByTheirAngles) {
  const Suite s = LoadSuite(SuitePath("smoke"));
  const Suite again = LoadSuite(SuitePath("smoke"));
  for (int k = 2; k < 4; ++k) {
    const Case& c = s.instances[k].problem_case;
    EXPECT_EQ(c.target_q[0], again.instances[k].problem_case.target_q[0]);  // seeded
    const Tip tip = PendubotModel(LumpedFromChain(c.model)).ForwardKinematics(c.target_q[0], c.target_q[1]);
    const double r = std::hypot(tip.x, tip.y);
    EXPECT_GT(r, 0.05);
    EXPECT_LT(r, 2.0);
    EXPECT_EQ(c.start_dq[0], 0.0);  // from rest
  }
  EXPECT_NE(s.instances[2].problem_case.target_q[0], s.instances[3].problem_case.target_q[0]);
}

TEST(Suite, ModelVariationsStayPositiveDefiniteAndWithinTheRelativeBand) {
  const SuiteFile f(Header() +
                    "[[generators]]\nkind = \"model_variation\"\nname = \"var\"\nbase = \"case_a\"\n"
                    "instances = 50\nrelative = 0.5\n[[optimizers]]\nname = \"pso\"\n");
  const Suite s = LoadSuite(f.path());
  ASSERT_EQ(s.instances.size(), 51u);
  const ModelParams base = LumpedFromChain(s.instances[0].problem_case.model);
  for (size_t k = 1; k < s.instances.size(); ++k) {
    const ModelParams m = LumpedFromChain(s.instances[k].problem_case.model);
    EXPECT_GT(m.a1 * m.a2, m.a3 * m.a3);
    EXPECT_LE(std::abs(m.a1 / base.a1 - 1), 0.5);
    EXPECT_LE(std::abs(m.a3 / base.a3 - 1), 0.5);
    EXPECT_EQ(s.instances[k].problem_case.target_q[0], 0.5);
  }
}

TEST(Suite, RandomStartsAreAtRestInsideTheRanges) {
  const SuiteFile f(Header() +
                    "[[generators]]\nkind = \"random_start\"\nname = \"st\"\nbase = \"case_a\"\n"
                    "instances = 10\nq1 = [0.0, 0.5]\nq2 = [-1.0, -0.5]\n[[optimizers]]\nname = \"pso\"\n");
  const Suite s = LoadSuite(f.path());
  for (size_t k = 1; k < s.instances.size(); ++k) {
    const Case& c = s.instances[k].problem_case;
    EXPECT_GE(c.start_q[0], 0.0);
    EXPECT_LE(c.start_q[0], 0.5);
    EXPECT_GE(c.start_q[1], -1.0);
    EXPECT_LE(c.start_q[1], -0.5);
    EXPECT_EQ(c.start_dq, std::vector<double>(2, 0.0));
  }
}

// A budget scaled for the dimension: each run's max_cost is the per-parameter budget times its
// instance's free parameters (8 on Case A, 16 on a three-link chain); a variant's own wins.
TEST(Suite, PerParameterBudgetScalesWithTheDimension) {
  const std::string cases = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/";
  const SuiteFile f("name = \"t\"\n[budget]\nmax_cost_per_parameter = 1000\n[[cases]]\nfile = \"" + cases +
                    "case_a.toml\"\n[[cases]]\nfile = \"" + cases +
                    "three_link_passive_middle.toml\"\n[[optimizers]]\nname = \"pso\"\n[[optimizers]]\n"
                    "name = \"pagmo.de\"\nmax_cost = 77\n");
  const Suite s = LoadSuite(f.path());
  ASSERT_EQ(s.instances.size(), 2u);
  EXPECT_EQ(s.max_cost, 0);
  EXPECT_EQ(s.MaxCost(s.variants[0], 8), 8000);
  EXPECT_EQ(s.MaxCost(s.variants[0], 16), 16000);
  EXPECT_EQ(s.MaxCost(s.variants[1], 16), 77);
  EXPECT_NE(ErrorOf("name = \"t\"\n[budget]\nmax_cost = 10\nmax_cost_per_parameter = 10\n"
                    "[[optimizers]]\nname = \"pso\"\n")
                .find("budget.max_cost_per_parameter: give max_cost or max_cost_per_parameter, not both"),
            std::string::npos);
}

TEST(RunList, OrderSeedsAndShards) {
  const Suite s = LoadSuite(SuitePath("smoke"));
  const std::vector<RunSpec> runs = MakeRunList(s);
  ASSERT_EQ(runs.size(), 16u);  // 4 instances x 2 variants x 2 repetitions
  EXPECT_EQ(runs[1].repetition, 1);
  EXPECT_EQ(runs[2].variant, 1);
  EXPECT_EQ(runs[4].instance, 1);
  // The seed is a pure function of (suite, case, instance, label, repetition), pinned here so that
  // a change of the derivation (which would silently change every result) fails a test.
  EXPECT_EQ(runs[0].seed, RunSeed("smoke", "case_a", 0, "pso", 0));
  EXPECT_EQ(RunSeed("smoke", "case_a", 0, "pso", 0), 15477450373386315292ULL);
  std::set<uint64_t> seeds;
  for (const RunSpec& r : runs) seeds.insert(r.seed);
  EXPECT_EQ(seeds.size(), runs.size());
  std::set<int> covered;
  for (int k = 1; k <= 3; ++k) {
    const Shard sh = ParseShard(std::to_string(k) + "/3");
    for (const RunSpec& r : runs)
      if (sh.Takes(r.index)) {
        EXPECT_TRUE(covered.insert(r.index).second);
      }
  }
  EXPECT_EQ(covered.size(), runs.size());
  EXPECT_THROW(ParseShard("0/3"), std::invalid_argument);
  EXPECT_THROW(ParseShard("4/3"), std::invalid_argument);
  EXPECT_THROW(ParseShard("1/3x"), std::invalid_argument);
}

// A generator's repetitions: every variant runs that often on its instances (the instances are the
// sample), the listed cases keep the variant's or the suite's.
TEST(RunList, GeneratorRepetitionsApplyToItsInstances) {
  const SuiteFile f("repetitions = 3\n" + Header() +
                    "[[generators]]\nkind = \"random_target\"\nname = \"g\"\nbase = \"case_a\"\ninstances = 4\n"
                    "seed = 1\ntarget = \"tip\"\nrepetitions = 1\n[[optimizers]]\nname = \"pso\"\n"
                    "[[optimizers]]\nname = \"pagmo.de\"\nrepetitions = 5\n");
  const Suite s = LoadSuite(f.path());
  std::map<std::pair<int, int>, int> runs;  // (instance, variant) -> runs
  for (const RunSpec& r : MakeRunList(s)) ++runs[{r.instance, r.variant}];
  EXPECT_EQ(runs.at({0, 0}), 3);  // case_a: the suite's
  EXPECT_EQ(runs.at({0, 1}), 5);  // the variant's
  for (int i = 1; i <= 4; ++i) {
    EXPECT_EQ(runs.at({i, 0}), 1);
    EXPECT_EQ(runs.at({i, 1}), 1);
  }
}

// A seed-independent method (DIRECT-L) runs once per instance; the others `repetitions` times.
TEST(RunList, SeedIndependentMethodRunsOncePerInstance) {
  const SuiteFile f("repetitions = 3\n" + Header() + "[[cases]]\nfile = \"" + std::string(PENDUBENCH_SOURCE_DIR) +
                    "/experiments/cases/case_b.toml\"\n[[optimizers]]\nname = \"pso\"\n"
                    "[[optimizers]]\nname = \"nlopt.gn_direct_l\"\n");
  const Suite s = LoadSuite(f.path());
  ASSERT_EQ(s.variants.size(), 2u);
  EXPECT_FALSE(s.variants[0].seed_independent);
  EXPECT_TRUE(s.variants[1].seed_independent);
  std::map<int, int> per_variant;
  for (const RunSpec& r : MakeRunList(s)) {
    ++per_variant[r.variant];
    if (r.variant == 1) {
      EXPECT_EQ(r.repetition, 0);
    }
  }
  EXPECT_EQ(per_variant[0], 2 * 3);  // 2 cases x 3 repetitions
  EXPECT_EQ(per_variant[1], 2);      // 2 cases x 1
}

TEST(SuiteErrors, UnknownKeyNamesItAndTheAllowedOnes) {
  const std::string m = ErrorOf("bogus = 1\n" + Header() + "[[optimizers]]\nname = \"pso\"\n");
  EXPECT_NE(m.find("bogus: unknown key; allowed: "), std::string::npos) << m;
  EXPECT_NE(m.find("repetitions"), std::string::npos) << m;
  const std::string n = ErrorOf(Header() + "[[optimizers]]\nname = \"pso\"\nswarm = 3\n");
  EXPECT_NE(n.find("optimizers[0].swarm: unknown key"), std::string::npos) << n;
}

TEST(SuiteErrors, BadOptionIsCheckedAtLoadTime) {
  const std::string m = ErrorOf(Header() + "[[optimizers]]\nname = \"pso\"\noptions = { swarm_sise = 3 }\n");
  EXPECT_NE(m.find("optimizers[0].options: pso: unknown option 'swarm_sise'"), std::string::npos) << m;
  const std::string v = ErrorOf(Header() + "[[optimizers]]\nname = \"pso\"\noptions = { swarm_size = 1 }\n");
  EXPECT_NE(v.find("optimizers[0].options: pso: option 'swarm_size' must be >= 2"), std::string::npos) << v;
}

TEST(SuiteErrors, UnknownOptimizerListsTheRegisteredOnes) {
  const std::string m = ErrorOf(Header() + "[[optimizers]]\nname = \"simplex\"\n");
  EXPECT_NE(m.find("optimizers[0].name: unknown optimizer 'simplex'; registered: "), std::string::npos) << m;
  EXPECT_NE(m.find("pso"), std::string::npos) << m;
}

TEST(SuiteErrors, BadValues) {
  const std::string opt = "[[optimizers]]\nname = \"pso\"\n";
  EXPECT_NE(ErrorOf("repetitions = 0\n" + Header() + opt).find(": repetitions: must be an integer in [1, "),
            std::string::npos);
  EXPECT_NE(ErrorOf("repetitions = 2.5\n" + Header() + opt).find(": repetitions: must be an integer"),
            std::string::npos);
  EXPECT_NE(ErrorOf("name = \"t\"\n[budget]\nmax_cost = 0\n" + opt).find("budget.max_cost: give max_cost > 0"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(Header() + opt + "[[optimizers]]\nname = \"pso\"\n").find("optimizers[1].label: \"pso\" appears twice"),
      std::string::npos);
  EXPECT_NE(ErrorOf(Header() + opt + "[statistics]\ntargets = [1e-3, 1e-2]\n").find("statistics.targets: "),
            std::string::npos);
  EXPECT_NE(ErrorOf(Header() + opt + "[[cases]]\nfile = \"nope.toml\"\n").find("cases[1].file: "), std::string::npos);
  EXPECT_NE(ErrorOf(Header() + opt +
                    "[[generators]]\nkind = \"random_target\"\nname = \"g\"\nbase = \"case_a\"\n"
                    "instances = 2\ntarget = \"tip\"\nradius = [0.5, 2.5]\n")
                .find("generators[0].radius: must lie inside the reachable annulus"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Header() + opt + "[[generators]]\nkind = \"random_walk\"\n").find("generators[0].kind: "),
            std::string::npos);
}

TEST(SuiteErrors, InlineCaseErrorsNameTheSuiteAndKey) {
  const std::string m = ErrorOf(
      "name = \"t\"\n[budget]\nmax_cost = 10\n[[optimizers]]\nname = \"pso\"\n"
      "[[cases]]\ninline = { name = \"x\", model = { a = [1.0, 0.1, 2.0] }, "
      "start = { q = [0.0, 0.0], dq = [0.0, 0.0] }, target = { q = [0.5, -1.0] } }\n");
  EXPECT_NE(m.find("cases[0].inline"), std::string::npos) << m;
}

}  // namespace
}  // namespace pendubench

namespace pendubench {
namespace {

// random_arm: seeded arms drawn link by link inside the stated ranges, one passive joint, the
// target within `move` of the start; two links with joint 1 passive get the reachable q1.
TEST(Suite, RandomArmsAreSeededInsideTheirRangesAndReachable) {
  const std::string body =
      "name = \"t\"\n[budget]\nmax_cost = 100\n[[generators]]\nkind = \"random_arm\"\nname = \"arms\"\n"
      "instances = 40\nseed = 5\nlinks = [2, 4]\nmass = [0.5, 1.5]\nlength = [0.5, 1.0]\ncom = [0.4, 0.6]\n"
      "inertia = [0.05, 0.1]\nstart = [-0.2, 0.2]\nmove = [-0.4, 0.4]\n[[optimizers]]\nname = \"pso\"\n";
  const SuiteFile f(body), g(body);
  const Suite s = LoadSuite(f.path()), again = LoadSuite(g.path());
  ASSERT_EQ(s.instances.size(), 40u);
  int passive_first_pairs = 0;
  for (size_t k = 0; k < s.instances.size(); ++k) {
    const SuiteInstance& inst = s.instances[k];
    const Case& c = inst.problem_case;
    EXPECT_EQ(c.name, "arms#" + std::to_string(k + 1));
    EXPECT_EQ(ResolvedText(c), ResolvedText(again.instances[k].problem_case));  // seeded
    EXPECT_GE(c.links(), 2);
    EXPECT_LE(c.links(), 4);
    ASSERT_EQ(inst.arm_links.size(), static_cast<size_t>(c.links()));
    for (const LinkParams& l : inst.arm_links) {
      EXPECT_GE(l.m, 0.5);
      EXPECT_LE(l.m, 1.5);
      EXPECT_GE(l.l, 0.5);
      EXPECT_LE(l.l, 1.0);
      EXPECT_GE(l.lc / l.l, 0.4 - 1e-12);
      EXPECT_LE(l.lc / l.l, 0.6 + 1e-12);
      EXPECT_GE(l.i / (l.m * l.l * l.l), 0.05 - 1e-12);
      EXPECT_LE(l.i / (l.m * l.l * l.l), 0.1 + 1e-12);
    }
    ASSERT_EQ(c.model.passive.size(), 1u);
    EXPECT_EQ(c.integrator.steps, 0);  // the fidelity is the project's choice
    EXPECT_EQ(c.layout.num_series(), c.links() - 1);
    for (int j = 0; j < c.links(); ++j) {
      EXPECT_GE(c.start_q[j], -0.2);
      EXPECT_LE(c.start_q[j], 0.2);
      if (c.links() == 2 && c.model.passive[0] == 1 && j == 0) continue;
      EXPECT_LE(std::abs(c.target_q[j] - c.start_q[j]), 0.4);
    }
    if (c.links() == 2 && c.model.passive[0] == 1) {
      ++passive_first_pairs;
      EXPECT_EQ(UnreachableTarget(c), "");
      EXPECT_DOUBLE_EQ(c.target_q[0], PassiveFirstReachableQ1(c.model, c.start_q[0], c.start_q[1], c.target_q[1]));
    }
  }
  EXPECT_GT(passive_first_pairs, 0);
}

TEST(Suite, RandomArmRangesAreChecked) {
  const std::string head =
      "name = \"t\"\n[budget]\nmax_cost = 100\n[[generators]]\nkind = \"random_arm\"\nname = \"a\"\ninstances = 2\n";
  const std::string tail = "[[optimizers]]\nname = \"pso\"\n";
  EXPECT_NE(ErrorOf(head + "links = [1, 3]\n" + tail).find("generators[0].links: must be [least, most]"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "mass = [0.0, 1.0]\n" + tail).find("generators[0].mass: must be [lo, hi] with 0 < lo"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "passive = \"middle\"\n" + tail).find("generators[0].passive"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "base = \"case_a\"\n" + tail).find("generators[0].base: unknown key"), std::string::npos);
}

// A generator on a two-link arm with joint 1 passive draws only reachable targets, and refuses one
// it cannot make reachable.
TEST(Suite, GeneratorsOnAPassiveFirstPairDrawOnlyReachableTargets) {
  const std::string arm =
      "[[cases]]\ninline = { name = \"pf\", model = { passive = [1], links = ["
      "{ m = 1.0, L = 1.0, Lc = 0.5, I = 0.3333333333333333, inertia_about = \"joint\" },"
      "{ m = 1.0, L = 1.0, Lc = 0.5, I = 0.3333333333333333, inertia_about = \"joint\" }] },"
      " start = { q = [0.0, 0.0] }, target = { q = [0.0, 0.0] } }\n";
  const SuiteFile f("name = \"t\"\n[budget]\nmax_cost = 100\n" + arm +
                    "[[generators]]\nkind = \"random_target\"\nname = \"tg\"\nbase = \"pf\"\ninstances = 5\n"
                    "q1 = [-0.5, 0.5]\nq2 = [-0.5, 0.5]\n[[optimizers]]\nname = \"pso\"\n");
  const Suite s = LoadSuite(f.path());
  for (size_t k = 1; k < s.instances.size(); ++k) EXPECT_EQ(UnreachableTarget(s.instances[k].problem_case), "");
  const std::string m = ErrorOf("name = \"t\"\n[budget]\nmax_cost = 100\n" + arm +
                                "[[generators]]\nkind = \"random_start\"\nname = \"st\"\nbase = \"pf\"\ninstances = 3\n"
                                "q1 = [0.1, 0.5]\nq2 = [0.1, 0.5]\n[[optimizers]]\nname = \"pso\"\n");
  EXPECT_NE(m.find("unreachable"), std::string::npos) << m;
}

}  // namespace
}  // namespace pendubench

namespace pendubench {
namespace {

// An arm whose calibration no rung of the ladder meets (arms#68 of the committed random-arm study:
// its near-target calibration points are motions the fast model follows to 1.5e-7 only at 1920
// steps) runs at the base steps, which the run refines where its solutions need it, and says so.
TEST(Suite, AnUnmetFidelityCalibrationRunsAtTheBaseSteps) {
  const Suite s = LoadSuite(std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/suites/arms/arms.toml");
  ASSERT_GE(s.instances.size(), 68u);
  const Case& c = s.instances[67].problem_case;
  ASSERT_EQ(c.name, "arms#68");
  const FidelityChoice f = ChooseFidelity(c);
  EXPECT_TRUE(f.automatic);
  EXPECT_FALSE(f.met);
  EXPECT_EQ(f.steps, IntegratorSettings::kBaseSteps);
  EXPECT_GT(f.error, fidelity::kTolerance);  // at the last rung
  EXPECT_NE(f.Describe().find("no rung within 1e-07"), std::string::npos) << f.Describe();
  EXPECT_EQ(SteeringProblem(c).steps(), IntegratorSettings::kBaseSteps);
}

}  // namespace
}  // namespace pendubench
