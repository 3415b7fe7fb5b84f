#include "core/model.h"

#include <gtest/gtest.h>

#include <cmath>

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
  EXPECT_NEAR(M[0] * d.dq1 + M[1] * d.dq2 + H[0], tau, 1e-12);    // eq. 1, row 1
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

}  // namespace
}  // namespace pendubench
