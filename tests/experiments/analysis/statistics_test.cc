// The report's statistics against fixtures computed by hand.
#include "experiments/analysis/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "experiments/suite/suite.h"

namespace pendubench {
namespace {

TEST(Wilson, EightOfTen) {
  // p = 0.8, z^2 = 3.8415: centre 0.99207 / 1.38415 = 0.71674, half-width 1.41599 * 0.160011.
  const Interval w = WilsonInterval(8, 10);
  EXPECT_NEAR(w.lo, 0.49016, 1e-4);
  EXPECT_NEAR(w.hi, 0.94331, 1e-4);
}

TEST(Wilson, NoSuccessHasUpperBoundZSquaredOverNPlusZSquared) {
  const Interval w = WilsonInterval(0, 4);
  EXPECT_DOUBLE_EQ(w.lo, 0.0);
  const double z2 = 1.959963984540054 * 1.959963984540054;
  EXPECT_NEAR(w.hi, z2 / (4 + z2), 1e-12);
  EXPECT_NEAR(WilsonInterval(4, 4).lo, 1 - z2 / (4 + z2), 1e-12);
}

TEST(Ert, CocoDefinition) {
  // Two successes after 100 and 200, two failures that spent 1000 each: (100+200+1000+1000)/2.
  EXPECT_DOUBLE_EQ(Ert({100, 200, 1000, 1000}, {true, true, false, false}), 1150.0);
  EXPECT_DOUBLE_EQ(Ert({100, 300}, {true, true}), 200.0);
  EXPECT_TRUE(std::isinf(Ert({100, 300}, {false, false})));
}

TEST(Ert, BootstrapIsSeededAndBracketsTheEstimate) {
  const std::vector<double> cost = {100, 200, 150, 1000, 120, 1000, 90, 300};
  const std::vector<bool> ok = {true, true, true, false, true, false, true, true};
  const Interval a = BootstrapErt(cost, ok, 1000, 42), b = BootstrapErt(cost, ok, 1000, 42);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  const double ert = Ert(cost, ok);
  EXPECT_LT(a.lo, ert);
  EXPECT_GT(a.hi, ert);
  const Interval all_ok = BootstrapErt({50, 50, 50}, {true, true, true}, 1000, 1);
  EXPECT_DOUBLE_EQ(all_ok.lo, 50.0);
  EXPECT_DOUBLE_EQ(all_ok.hi, 50.0);
}

TEST(Quartiles, TypeSevenAndNonFiniteLeftOut) {
  const Quartiles q = ComputeQuartiles({4, 1, 3, 2, std::nan(""), INFINITY});
  EXPECT_EQ(q.n, 4);
  EXPECT_DOUBLE_EQ(q.q1, 1.75);
  EXPECT_DOUBLE_EQ(q.median, 2.5);
  EXPECT_DOUBLE_EQ(q.q3, 3.25);
}

TEST(Profiles, PerformanceProfileOfFourProblems) {
  // Ratios: solver 0 {1, 2, inf, inf}; solver 1 {2, 1, 1, inf} (problem 3 unsolved by both).
  const std::vector<std::vector<double>> t = {{1, 2}, {4, 2}, {kInf, 3}, {kInf, kInf}};
  const std::vector<Curve> p = PerformanceProfiles(t);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].x, (std::vector<double>{1, 2}));
  EXPECT_EQ(p[0].y, (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(p[1].x, (std::vector<double>{1, 2}));
  EXPECT_EQ(p[1].y, (std::vector<double>{0.5, 0.75}));
}

TEST(Profiles, DataProfileDividesByDimensionPlusOne) {
  const std::vector<Curve> d = DataProfiles({{10}, {30}, {kInf}}, {4, 2, 3});
  EXPECT_EQ(d[0].x, (std::vector<double>{2, 10}));
  ASSERT_EQ(d[0].y.size(), 2u);
  EXPECT_DOUBLE_EQ(d[0].y[0], 1.0 / 3);
  EXPECT_DOUBLE_EQ(d[0].y[1], 2.0 / 3);
}

TEST(Ecdf, FractionOfPairsReachedByEachBudget) {
  EXPECT_EQ(Ecdf({1, 5, kInf, 3}, {0.5, 3, 10}), (std::vector<double>{0, 0.5, 0.75}));
}

TEST(RankSum, SeparatedSamples) {
  // U = 0; mean 4.5, variance 3*3/12*7 = 5.25.
  const RankSum r = MannWhitney({1, 2, 3}, {4, 5, 6});
  EXPECT_DOUBLE_EQ(r.u, 0.0);
  EXPECT_NEAR(r.z, -4.5 / std::sqrt(5.25), 1e-12);
  EXPECT_NEAR(r.p, 0.04953, 1e-4);
}

TEST(RankSum, TieCorrection) {
  // {1,2,2} vs {2,3,4}: mid-rank 3 for the three 2s; rank sum 7, U = 1; variance 0.75 (7 - 24/30) = 4.65.
  const RankSum r = MannWhitney({1, 2, 2}, {2, 3, 4});
  EXPECT_DOUBLE_EQ(r.u, 1.0);
  EXPECT_NEAR(r.z, -3.5 / std::sqrt(4.65), 1e-12);
  EXPECT_NEAR(r.p, 0.1046, 1e-3);
  EXPECT_DOUBLE_EQ(MannWhitney({1, 1}, {1, 1}).p, 1.0);  // all tied: no evidence
}

TEST(Holm, StepDownWithMonotonicity) {
  // Sorted 0.01 (x3 = 0.03), 0.03 (x2 = 0.06), 0.04 (x1 = 0.04 -> raised to 0.06).
  const std::vector<double> adj = HolmAdjust({0.01, 0.04, 0.03});
  EXPECT_NEAR(adj[0], 0.03, 1e-15);
  EXPECT_NEAR(adj[1], 0.06, 1e-15);
  EXPECT_NEAR(adj[2], 0.06, 1e-15);
  EXPECT_DOUBLE_EQ(HolmAdjust({0.6, 0.7})[0], 1.0);  // capped at 1
}

TEST(Hashes, Sha256KnownVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Hashes, SeparatorKeepsPartsApart) {
  EXPECT_NE(HashStrings({"ab", "c"}), HashStrings({"a", "bc"}));
  EXPECT_EQ(HashStrings({"smoke", "case_a"}), HashStrings({"smoke", "case_a"}));
}

TEST(LogGrid, EndpointsAndSpacing) {
  const std::vector<double> g = LogGrid(1, 1000, 4);
  ASSERT_EQ(g.size(), 4u);
  EXPECT_NEAR(g[0], 1, 1e-12);
  EXPECT_NEAR(g[1], 10, 1e-12);
  EXPECT_NEAR(g[3], 1000, 1e-9);
}

}  // namespace
}  // namespace pendubench
