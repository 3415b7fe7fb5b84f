#include "core/model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/fourier.h"

namespace pendubench {
namespace {

const ModelParams kCaseA{1.333, 0.333, 0.5, 1.0, 1.0};

TEST(Model, RejectsInvalidParametersNamingTheField) {
  auto message = [](ModelParams p) {
    try {
      ValidateModel(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message({1, 0, 0.1, 1, 1}).find("'a2'"), std::string::npos);
  EXPECT_NE(message({1, 1, 0.1, -1, 1}).find("'l1'"), std::string::npos);
  EXPECT_NE(message({1, 1, 0.1, 1, 0}).find("'l2'"), std::string::npos);
  EXPECT_NE(message({NAN, 1, 0.1, 1, 1}).find("'a1'"), std::string::npos);
  EXPECT_NE(message({1, 1, 1.0, 1, 1}).find("a1 a2 > a3^2"), std::string::npos);
  EXPECT_EQ(message(kCaseA), "accepted");
}

TEST(Model, FromPhysicalWithInertiaAboutJointOrCentre) {
  LinkParams link{1, 1, 0.5, 0.333, InertiaAbout::kJoint};
  ModelParams p = FromPhysical(link, link);
  EXPECT_NEAR(p.a1, 1.333, 1e-12);
  EXPECT_NEAR(p.a2, 0.333, 1e-12);
  EXPECT_NEAR(p.a3, 0.5, 1e-12);
  link.about = InertiaAbout::kCentreOfMass;
  p = FromPhysical(link, link);
  EXPECT_NEAR(p.a1, 1.583, 1e-12);
  EXPECT_NEAR(p.a2, 0.583, 1e-12);
}

TEST(Model, DerivativeSatisfiesEquationOfMotionAndPassiveJoint) {
  const PendubotModel m(kCaseA);
  const State<double> x{0.3, -0.7, 1.1, -2.3};
  const double tau = 1.7;
  const State<double> d = m.Derivative(x, tau);
  const auto M = m.Inertia(x.q2);
  const auto H = m.Coriolis(x);
  EXPECT_NEAR(M[0] * d.dq1 + M[1] * d.dq2 + H[0], tau, 1e-12);     // eq. 1, row 1
  EXPECT_NEAR(m.PassiveJointResidual(x, d.dq1, d.dq2), 0, 1e-12);  // eq. 7
}

TEST(Model, KineticEnergyIsPositiveDefinite) {
  const PendubotModel m(kCaseA);
  for (double q2 = -3; q2 <= 3; q2 += 0.5) {
    EXPECT_GT(m.KineticEnergy(State<double>{0, q2, 1, -1}), 0);
    EXPECT_GT(m.KineticEnergy(State<double>{0, q2, 0.2, 0}), 0);
  }
}

TEST(Model, InverseKinematicsRoundTripsOnBothBranches) {
  const PendubotModel m({1.333, 0.333, 0.5, 1.0, 0.7});
  for (const Tip tip : {Tip{0.4, 1.2}, Tip{-1.1, 0.3}, Tip{0.5, -0.9}}) {
    const auto sols = m.InverseKinematics(tip);
    EXPECT_GE(sols[0].q2, 0);
    EXPECT_LE(sols[1].q2, 0);
    for (const Angles& a : sols) {
      const Tip back = m.ForwardKinematics(a.q1, a.q2);
      EXPECT_NEAR(back.x, tip.x, 1e-12);
      EXPECT_NEAR(back.y, tip.y, 1e-12);
    }
  }
  EXPECT_THROW(m.InverseKinematics({2.0, 0.0}), std::invalid_argument);  // beyond L1 + L2
  EXPECT_THROW(m.InverseKinematics({0.1, 0.0}), std::invalid_argument);  // inside |L1 - L2|
}

TEST(Fourier, TorqueIntegratesToZeroOverOnePeriodAndVanishesAfter) {
  Harmonics<double> h;
  h.d = 4;
  h.w = 4.57;
  const double a[4] = {3.81, 4.65, 3.84, 1.2}, phi[4] = {0, 4.16, 2.41, 5.71};
  for (int i = 0; i < 4; ++i) {
    h.a[i] = a[i];
    h.phi[i] = phi[i];
  }
  const double tf = 2 * M_PI / h.w;
  const int n = 20000;  // Simpson's rule
  double sum = FourierTorque(h, 0.0) + FourierTorque(h, tf * (1 - 1e-15));
  for (int k = 1; k < n; ++k) sum += (k % 2 ? 4 : 2) * FourierTorque(h, tf * k / n);
  EXPECT_NEAR(sum * tf / (3 * n), 0.0, 1e-10);
  EXPECT_EQ(FourierTorque(h, tf), 0.0);
  EXPECT_EQ(FourierTorque(h, tf + 1.0), 0.0);
}

TEST(Fourier, PaperLayoutHasEightFreeParametersAndAnyHarmonicCount) {
  const ControllerLayout paper = ControllerLayout::Paper(4);
  const std::vector<std::string> names{"w", "A1", "A2", "A3", "A4", "phi2", "phi3", "phi4"};
  EXPECT_EQ(paper.free_names(), names);
  for (int d = 1; d <= 12; ++d) EXPECT_EQ(ControllerLayout::Paper(d).num_free(), 2 * d);
  const std::vector<double> theta{4.57, 3.81, 4.65, 3.84, 0, 4.16, 2.41, 5.71};
  const Harmonics<double> h = paper.Expand(theta.data());
  EXPECT_EQ(h.phi[0], 0.0);
  EXPECT_EQ(h.phi[1], 4.16);
  EXPECT_EQ(paper.ThetaFromFull(paper.FullValues(theta)), theta);
  EXPECT_THROW(ControllerLayout::Paper(kMaxHarmonics + 1), std::invalid_argument);
}

// ---- n-link chains ----

std::vector<LinkParams> UniformRods(int n) {
  return std::vector<LinkParams>(n, LinkParams{1.0, 1.0, 0.5, 1.0 / 3, InertiaAbout::kJoint});
}

// Random-ish but fixed link data (inertia about the centre of mass) and states.
std::vector<LinkParams> MixedLinks(int n) {
  std::vector<LinkParams> links;
  for (int k = 0; k < n; ++k)
    links.push_back({0.7 + 0.3 * k, 0.8 + 0.1 * k, 0.3 + 0.05 * k, 0.02 + 0.01 * k, InertiaAbout::kCentreOfMass});
  return links;
}

template <int N>
ChainState<double, N> SomeState(double seed) {
  ChainState<double, N> x;
  for (int j = 0; j < N; ++j) {
    x.q[j] = std::sin(seed * (j + 1) + 0.3);
    x.dq[j] = 1.5 * std::cos(seed * (j + 2) - 0.2);
  }
  return x;
}

// E from the geometry directly: centre-of-mass velocities of each link and its own rotation.
template <int N>
double KineticEnergyFromGeometry(const std::vector<LinkParams>& links, const ChainState<double, N>& x) {
  double phi = 0, dphi = 0, vx = 0, vy = 0, e = 0;  // (vx, vy): velocity of link k's joint
  for (int k = 0; k < N; ++k) {
    phi += x.q[k];
    dphi += x.dq[k];
    const LinkParams& l = links[k];
    const double ic = l.about == InertiaAbout::kJoint ? l.i - l.m * l.lc * l.lc : l.i;
    const double cx = vx + l.lc * std::cos(phi) * dphi, cy = vy - l.lc * std::sin(phi) * dphi;  // d/dt (sin, cos)
    e += 0.5 * l.m * (cx * cx + cy * cy) + 0.5 * ic * dphi * dphi;
    vx += l.l * std::cos(phi) * dphi;
    vy -= l.l * std::sin(phi) * dphi;
  }
  return e;
}

template <int N>
void CheckChainAgainstGeometry(const std::vector<int>& passive) {
  for (const auto& links : {UniformRods(N), MixedLinks(N)}) {
    const ChainModel<N> model(ChainFromLinks(links, passive));
    for (double seed : {0.1, 0.7, 2.3}) {
      const auto x = SomeState<N>(seed);
      const double e_geometry = KineticEnergyFromGeometry<N>(links, x);
      EXPECT_NEAR(model.KineticEnergy(x), e_geometry, 1e-13 * std::max(1.0, e_geometry));
      // E = 1/2 q'^T M q' with the relative-angle M = S^T M_abs S.
      const auto m = model.Inertia(x.q);
      double e = 0;
      for (int i = 0; i < N; ++i)
        for (int k = 0; k < N; ++k) e += 0.5 * m[i][k] * x.dq[i] * x.dq[k];
      EXPECT_NEAR(e, model.KineticEnergy(x), 1e-13 * std::max(1.0, e));
      // The accelerations solve M q'' + H = tau (a different path: relative M and H, no LDL).
      std::array<double, N> tau{};
      for (int j = 0; j < N; ++j)
        if (model.active(j)) tau[j] = 0.8 - 0.3 * j;
      const auto ddq = model.Accelerations(x, tau);
      const auto h = model.Coriolis(x);
      for (int i = 0; i < N; ++i) {
        double lhs = h[i];
        for (int k = 0; k < N; ++k) lhs += m[i][k] * ddq[k];
        EXPECT_NEAR(lhs, tau[i], 1e-12 * std::max(1.0, std::abs(h[i]))) << "joint " << i + 1;
      }
    }
  }
}

TEST(ChainModel, EnergyFromGeometryAndEquationsOfMotionForThreeAndFourLinks) {
  CheckChainAgainstGeometry<3>({3});
  CheckChainAgainstGeometry<3>({2});
  CheckChainAgainstGeometry<3>({1});
  CheckChainAgainstGeometry<4>({3});
  CheckChainAgainstGeometry<4>({2, 4});
  CheckChainAgainstGeometry<6>({1, 6});
}

// n = 2 with joint 2 passive is the paper's model: the same M, H and accelerations to 1e-14.
TEST(ChainModel, TwoLinksEqualThePendubot) {
  for (const ModelParams& p : {kCaseA, ModelParams{0.447, 0.420, 0.195, 1, 1}}) {
    const PendubotModel two(p);
    const ChainModel<2> chain(ChainFromLumped(p));
    for (double seed : {0.1, 0.7, 2.3, 5.0}) {
      const auto x = SomeState<2>(seed);
      const State<double> s{x.q[0], x.q[1], x.dq[0], x.dq[1]};
      const double tau1 = 1.7 * std::sin(3 * seed);
      const State<double> d = two.Derivative(s, tau1);
      const auto ddq = chain.Accelerations(x, {tau1, 0.0});
      EXPECT_NEAR(ddq[0], d.dq1, 1e-14 * std::max(1.0, std::abs(d.dq1)));
      EXPECT_NEAR(ddq[1], d.dq2, 1e-14 * std::max(1.0, std::abs(d.dq2)));
      const auto m = chain.Inertia(x.q);
      const auto m2 = two.Inertia(s.q2);
      EXPECT_NEAR(m[0][0], m2[0], 1e-14);
      EXPECT_NEAR(m[0][1], m2[1], 1e-14);
      EXPECT_NEAR(m[1][1], m2[2], 1e-14);
      EXPECT_NEAR(chain.KineticEnergy(x), two.KineticEnergy(s), 1e-14);
      EXPECT_NEAR(chain.AngularMomentum(x), two.AngularMomentum(s), 1e-14);
      const Tip t = chain.ForwardKinematics(x.q), t2 = two.ForwardKinematics(s.q1, s.q2);
      EXPECT_NEAR(t.x, t2.x, 1e-15);
      EXPECT_NEAR(t.y, t2.y, 1e-15);
    }
  }
  // Physical data give the same lumped coefficients as FromPhysical.
  const LinkParams rod{1.0, 1.0, 0.5, 0.333, InertiaAbout::kJoint};
  const ChainParams c = ChainFromLinks({rod, rod}, {2});
  const ModelParams p = FromPhysical(rod, rod);
  EXPECT_DOUBLE_EQ(c.mu[0][0], p.a1);
  EXPECT_DOUBLE_EQ(c.mu[1][1], p.a2);
  EXPECT_DOUBLE_EQ(c.mu[0][1], p.a3);
}

TEST(ChainModel, RejectsInvalidChainsNamingTheField) {
  auto message = [](std::vector<LinkParams> links, std::vector<int> passive) {
    try {
      ChainFromLinks(links, passive);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(UniformRods(3), {2}), "accepted");
  EXPECT_NE(message(UniformRods(1), {1}).find("2 to 6 links"), std::string::npos);
  EXPECT_NE(message(UniformRods(7), {1}).find("2 to 6 links"), std::string::npos);
  EXPECT_NE(message(UniformRods(3), {4}).find("joint 4, which does not exist"), std::string::npos);
  EXPECT_NE(message(UniformRods(3), {1, 2, 3}).find("at least one must be active"), std::string::npos);
  EXPECT_NE(message(UniformRods(3), {}).find("at least one joint"), std::string::npos);
  EXPECT_NE(message(UniformRods(3), {2, 2}).find("twice"), std::string::npos);
  auto bad = UniformRods(3);
  bad[1].m = 0;
  EXPECT_NE(message(bad, {2}).find("'links[1].m'"), std::string::npos);
  bad = UniformRods(3);
  bad[2] = {1.0, 1.0, 0.0, 0.0, InertiaAbout::kCentreOfMass};  // a point mass on its own joint
  EXPECT_NE(message(bad, {2}).find("not positive definite"), std::string::npos);
  bad = UniformRods(3);
  bad[0].i = 0.1;  // about the joint, below m Lc^2 = 0.25
  EXPECT_NE(message(bad, {2}).find("at least m Lc^2"), std::string::npos);
}

TEST(Fourier, ChainLayoutNamesOneSeriesPerActiveJoint) {
  const auto names = ControllerLayout::ParameterNames(2, {1, 3});
  const std::vector<std::string> expected{"w", "A1_1", "A1_2", "phi1_1", "phi1_2", "A3_1", "A3_2", "phi3_1", "phi3_2"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(ControllerLayout::ParameterNames(2, {2}), (std::vector<std::string>{"w", "A1", "A2", "phi1", "phi2"}));
  std::vector<ParameterSpec> full;
  for (const auto& n : names) full.push_back({n, true, 0, n == "w" ? 2.0 : -1.0, 3.0});
  const ControllerLayout layout(full, {1, 3});
  EXPECT_EQ(layout.harmonics(), 2);
  EXPECT_EQ(layout.num_series(), 2);
  const double theta[9] = {2.5, 1, 2, 0.1, 0.2, 3, 4, 0.3, 0.4};
  const JointHarmonics<double> h = layout.ExpandJoints(theta);
  ASSERT_EQ(h.joints, 2);
  EXPECT_EQ(h.joint[1].w, 2.5);
  EXPECT_EQ(h.joint[1].a[1], 4);
  EXPECT_EQ(h.joint[1].phi[0], 0.3);
  EXPECT_EQ(h.joint[0].a[0], 1);
}

}  // namespace
}  // namespace pendubench
