#include "core/case.h"

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "core/format.h"
#include "core/problem.h"
#include "tests/core/test_cases.h"
#include "tests/temp_dir.h"

namespace pendubench {
namespace {

const std::string kCases = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/";

Case FromString(const std::string& text) {
  return ParseCase(toml::parse(std::string_view(text), std::string_view("t.toml")), "t.toml");
}

// The CaseError message for `text`, or a test failure when it loads.
std::string ErrorOf(const std::string& text) {
  try {
    FromString(text);
  } catch (const CaseError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a CaseError for:\n" << text;
  return "";
}

const std::string kName = "name = \"t\"\n";
const std::string kModel = "[model]\na = [1.333, 0.333, 0.5]\nl1 = 1.0\nl2 = 1.0\n";
const std::string kStart = "[start]\nq = [0.0, 0.0]\n";
const std::string kTarget = "[target]\nq = [0.5, -1.0]\n";
const std::string kValid = kName + kModel + kStart + kTarget;

#define EXPECT_ERROR(text, fragment)                                 \
  do {                                                               \
    const std::string message = ErrorOf(text);                       \
    EXPECT_NE(message.find(fragment), std::string::npos) << message; \
  } while (0)

TEST(CaseFiles, CaseA) {
  const Case c = LoadCase(kCases + "case_a.toml");
  EXPECT_EQ(c.name, "case_a");
  EXPECT_EQ(c.source, kCases + "case_a.toml");
  EXPECT_NEAR(LumpedFromChain(c.model).a1, 1.333, 1e-12);
  EXPECT_NEAR(LumpedFromChain(c.model).a2, 0.333, 1e-12);
  EXPECT_NEAR(LumpedFromChain(c.model).a3, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(LumpedFromChain(c.model).l1, 1.0);
  EXPECT_DOUBLE_EQ(LumpedFromChain(c.model).l2, 1.0);
  EXPECT_EQ(c.start_q[0], 0.0);
  EXPECT_EQ(c.start_dq[1], 0.0);
  EXPECT_EQ(c.target_q[0], 0.5);
  EXPECT_EQ(c.target_q[1], -1.0);
  EXPECT_EQ(c.layout.harmonics(), 4);
  EXPECT_EQ(c.layout.num_free(), 8);
  EXPECT_EQ(c.layout.free_names(), (std::vector<std::string>{"w", "A1", "A2", "A3", "A4", "phi2", "phi3", "phi4"}));
  const Bounds b = c.layout.bounds();
  EXPECT_EQ(b.lower[0], 2.0);
  EXPECT_EQ(b.upper[0], 10.0);
  EXPECT_EQ(b.lower[1], -10.0);
  EXPECT_NEAR(b.upper[7], 2 * M_PI, 1e-15);
  EXPECT_EQ(c.beta[0], 1e-3);
  EXPECT_EQ(c.beta[1], 1e-3);
  EXPECT_EQ(c.eps0, 1e-10);
  ASSERT_TRUE(c.paper_solution.has_value());
  EXPECT_EQ(*c.paper_solution, (std::vector<double>{4.57, 3.81, 4.65, 3.84, 0, 0, 4.16, 2.41, 5.71}));
  ASSERT_TRUE(c.paper_tf_s.has_value());
  EXPECT_EQ(*c.paper_tf_s, 1.4);
  EXPECT_TRUE(c.disturbance.empty());
  EXPECT_EQ(c.horizon_s, 0.0);
  EXPECT_FALSE(c.notes.empty());
  for (const auto& n : c.notes) EXPECT_TRUE(n.rfind("ours:", 0) == 0 || n.rfind("paper:", 0) == 0) << n;
}

TEST(CaseFiles, CaseB) {
  const Case c = LoadCase(kCases + "case_b.toml");
  EXPECT_EQ(c.name, "case_b");
  EXPECT_EQ(LumpedFromChain(c.model).a1, 0.447);
  EXPECT_EQ(LumpedFromChain(c.model).a2, 0.420);
  EXPECT_EQ(LumpedFromChain(c.model).a3, 0.195);
  EXPECT_EQ(LumpedFromChain(c.model).l1, 1.0);
  EXPECT_EQ(c.start_q[0], 1.291);
  EXPECT_EQ(c.start_q[1], 1.588);
  EXPECT_EQ(c.start_dq[0], 0.0);
  EXPECT_EQ(c.target_q[0], 0.0);
  EXPECT_EQ(c.target_q[1], 0.0);
  EXPECT_EQ(c.layout.num_free(), 8);
  EXPECT_FALSE(c.paper_solution.has_value());
}

TEST(CaseFiles, CaseC) {
  const Case a = LoadCase(kCases + "case_a.toml");
  const Case c = LoadCase(kCases + "case_c.toml");
  EXPECT_EQ(c.name, "case_c");
  EXPECT_EQ(LumpedFromChain(c.model).a1, LumpedFromChain(a.model).a1);
  EXPECT_EQ(LumpedFromChain(c.model).a2, LumpedFromChain(a.model).a2);
  EXPECT_EQ(LumpedFromChain(c.model).a3, LumpedFromChain(a.model).a3);
  EXPECT_EQ(c.target_q[0], a.target_q[0]);
  EXPECT_EQ(c.target_q[1], a.target_q[1]);
  EXPECT_EQ(c.layout.free_names(), a.layout.free_names());
  EXPECT_EQ(c.paper_solution, a.paper_solution);
  EXPECT_EQ(c.horizon_s, 3.0);
  EXPECT_FALSE(c.observer.gain.has_value());
  EXPECT_EQ(c.observer.margin, 2.0);
  ASSERT_EQ(c.disturbance.terms.size(), 2u);
  for (double t : {0.0, 0.3, 1.7, 2.9}) EXPECT_NEAR(c.disturbance(t), 0.2 + 0.1 * std::sin(2 * t), 1e-15);
}

TEST(Case, DefaultsWhenOptionalTablesAreAbsent) {
  const Case c = FromString(kValid);
  EXPECT_EQ(c.title, "");
  EXPECT_EQ(c.start_dq[0], 0.0);
  EXPECT_EQ(c.layout.free_names(), ControllerLayout::Paper(4).free_names());
  EXPECT_EQ(c.layout.bounds().lower, ControllerLayout::Paper(4).bounds().lower);
  EXPECT_EQ(c.layout.bounds().upper, ControllerLayout::Paper(4).bounds().upper);
  EXPECT_EQ(c.layout.midpoint(), ControllerLayout::Paper(4).midpoint());
  EXPECT_EQ(c.beta[0], 1e-3);
  EXPECT_EQ(c.eps0, 1e-10);
  EXPECT_EQ(c.integrator.resolved_steps(), IntegratorSettings::kBaseSteps);
  EXPECT_EQ(c.integrator.rtol, 1e-12);
  EXPECT_TRUE(c.disturbance.empty());
  EXPECT_EQ(c.disturbance(1.0), 0.0);
  EXPECT_FALSE(c.paper_solution.has_value());
}

TEST(Case, IntegersAcceptedForNumbers) {
  const Case c = FromString(kName + "[model]\na = [4, 1, 1]\nl1 = 1\nl2 = 2\n" + kStart + "[target]\nq = [1, 0]\n" +
                            "[fitness]\nbeta1 = 0\nbeta2 = 1\n");
  EXPECT_EQ(LumpedFromChain(c.model).a1, 4.0);
  EXPECT_EQ(LumpedFromChain(c.model).l2, 2.0);
  EXPECT_EQ(c.target_q[0], 1.0);
  EXPECT_EQ(c.beta[0], 0.0);
}

TEST(Case, PhysicalModelCentreOfMass) {
  const Case c = FromString(kName +
                            "[model.link1]\nm = 1\nL = 1\nLc = 0.5\nI = 0.333\ninertia_about = \"com\"\n"
                            "[model.link2]\nm = 1\nL = 1\nLc = 0.5\nI = 0.333\ninertia_about = \"com\"\n" +
                            kStart + kTarget);
  EXPECT_NEAR(LumpedFromChain(c.model).a1, 1.583, 1e-12);
  EXPECT_NEAR(LumpedFromChain(c.model).a2, 0.583, 1e-12);
  EXPECT_NEAR(LumpedFromChain(c.model).a3, 0.5, 1e-12);
}

TEST(Case, ControllerFixedReplacesDefaultAndBoundsOverride) {
  const Case c = FromString(kValid +
                            "[controller]\nharmonics = 3\nfixed = { A3 = 0 }\n"
                            "bounds = { A1 = [-2, 5], w = [3, 4] }\n");
  EXPECT_EQ(c.layout.harmonics(), 3);
  // phi1 is free again: the explicit `fixed` replaced the paper's default.
  EXPECT_EQ(c.layout.free_names(), (std::vector<std::string>{"w", "A1", "A2", "phi1", "phi2", "phi3"}));
  const Bounds b = c.layout.bounds();
  EXPECT_EQ(b.lower[0], 3.0);
  EXPECT_EQ(b.upper[0], 4.0);
  EXPECT_EQ(b.lower[1], -2.0);
  EXPECT_EQ(b.upper[1], 5.0);
  EXPECT_EQ(b.lower[2], -10.0);
}

TEST(Case, PeriodicPhasesWidenOnlyTheFreePhases) {
  const Case bounded = FromString(kValid);
  const Case periodic = FromString(kValid + "[controller]\nphases = \"periodic\"\n");
  const Bounds a = bounded.layout.bounds(), b = periodic.layout.bounds();
  ASSERT_EQ(periodic.layout.free_names(), bounded.layout.free_names());  // phi1 stays fixed at 0
  for (size_t j = 0; j < 5; ++j) {                                       // w, A1..A4 unchanged
    EXPECT_EQ(b.lower[j], a.lower[j]);
    EXPECT_EQ(b.upper[j], a.upper[j]);
  }
  for (size_t j = 5; j < 8; ++j) {  // phi2..phi4: one period more on either side
    EXPECT_DOUBLE_EQ(b.lower[j], -2 * M_PI);
    EXPECT_DOUBLE_EQ(b.upper[j], 4 * M_PI);
  }
  // The fitness is periodic in a phase, so the wider box adds no new controllers.
  const SteeringProblem p(periodic);
  std::vector<double> theta = {4.57, 3.81, 4.65, 3.84, 0.5, 4.16, 2.41, 5.71};
  const double ft = p.Fitness(theta);
  theta[6] -= 2 * M_PI;
  EXPECT_NEAR(p.Fitness(theta), ft, 1e-9 * ft);
  EXPECT_ERROR(kValid + "[controller]\nphases = \"wrapped\"\n", "phases");
}

TEST(Case, TipTargetResolvesOnBothBranches) {
  const std::string model = "[model]\na = [1.333, 0.333, 0.5]\nl1 = 1.0\nl2 = 0.8\n";
  for (const char* elbow : {"up", "down"}) {
    const Case c = FromString(kName + model + kStart + "[target]\ntip = [0.9, 1.1]\nelbow = \"" + elbow + "\"\n");
    const Tip tip = PendubotModel(LumpedFromChain(c.model)).ForwardKinematics(c.target_q[0], c.target_q[1]);
    EXPECT_NEAR(tip.x, 0.9, 1e-12) << elbow;
    EXPECT_NEAR(tip.y, 1.1, 1e-12) << elbow;
    if (std::string(elbow) == "up") {
      EXPECT_GT(c.target_q[1], 0.0);
    } else {
      EXPECT_LT(c.target_q[1], 0.0);
    }
  }
}

TEST(Case, DisturbanceTerms) {
  const Case c = FromString(kValid +
                            "[disturbance]\nterms = [\n"
                            "  { kind = \"step\", value = 1.5, start = 1.0 },\n"
                            "  { kind = \"sinusoid\", amplitude = 2, omega = 3, phase = 0.5, start = 0.5 },\n"
                            "  { kind = \"constant\", value = -0.25 },\n]\n");
  EXPECT_DOUBLE_EQ(c.disturbance(0.2), -0.25);
  EXPECT_DOUBLE_EQ(c.disturbance(0.7), -0.25 + 2 * std::sin(3 * 0.7 + 0.5));
  EXPECT_DOUBLE_EQ(c.disturbance(1.0), -0.25 + 1.5 + 2 * std::sin(3 * 1.0 + 0.5));
}

TEST(Case, ClosedLoopVerificationNeedsSomethingToCloseTheLoopOn) {
  const std::string disturbed = kValid + "[disturbance]\nterms = [{ kind = \"constant\", value = 0.2 }]\n";
  EXPECT_FALSE(FromString(disturbed).verify_closed_loop);
  EXPECT_TRUE(FromString(disturbed + "[verification]\nclosed_loop = true\n").verify_closed_loop);
  EXPECT_FALSE(FromString(disturbed + "[verification]\nclosed_loop = false\n").verify_closed_loop);
  EXPECT_ERROR(kValid + "[verification]\nclosed_loop = true\n",
               "t.toml: verification.closed_loop: true needs a [disturbance], [observer] or [mismatch] section");
  EXPECT_ERROR(disturbed + "[verification]\nclosed_loop = 1\n",
               "verification.closed_loop: must be true or false, got integer 1");
  EXPECT_ERROR(disturbed + "[verification]\nclosed = true\n", "verification.closed: unknown key; allowed: closed_loop");
}

TEST(Case, ObserverComponents) {
  EXPECT_TRUE(FromString(kValid + "[observer]\n").observer.estimate_d2);
  EXPECT_TRUE(FromString(kValid + "[observer]\ncomponents = 2\n").observer.estimate_d2);
  EXPECT_FALSE(FromString(kValid + "[observer]\ncomponents = 1\n").observer.estimate_d2);
  EXPECT_ERROR(kValid + "[observer]\ncomponents = 3\n", "observer.components: must be 1 (d_hat2 held at zero) or 2");
}

TEST(CaseErrors, UnknownKeys) {
  EXPECT_ERROR("colour = 1\n" + kValid, "t.toml: colour: unknown key; allowed: name, title");
  EXPECT_ERROR(kValid + "[fitness]\nbeta3 = 1\n",
               "t.toml: fitness.beta3: unknown key; allowed: beta, beta1, beta2, eps0");
  EXPECT_ERROR(kName + "[model.link1]\nm = 1\nL = 1\nLc = 0.5\nI = 0.3\ninertia_about = \"com\"\nmass = 2\n",
               "model.link1.mass: unknown key");
  EXPECT_ERROR(kValid + "[disturbance]\nterms = [{ kind = \"constant\", value = 1, omega = 2 }]\n",
               "disturbance.terms[0].omega: unknown key; allowed: kind, value, start");
}

TEST(CaseErrors, WrongTypes) {
  EXPECT_ERROR(kValid + "[fitness]\nbeta1 = \"small\"\n",
               "t.toml: fitness.beta1: must be a finite number >= 0, got string \"small\"");
  EXPECT_ERROR(kValid + "[controller]\nharmonics = 4.0\n",
               "controller.harmonics: must be an integer from 1 to 16, got float 4");
  EXPECT_ERROR(kName + "[model]\na = [1.333, \"x\", 0.5]\nl1 = 1\nl2 = 1\n" + kStart + kTarget,
               "model.a[1]: must be a finite number");
  EXPECT_ERROR(kName + kModel + "[start]\nq = [0.0]\n" + kTarget, "start.q: must be an array of 2 numbers");
  EXPECT_ERROR("name = 3\n" + kModel + kStart + kTarget, "t.toml: name: must be a string, got integer 3");
  EXPECT_ERROR("model = 3\n" + kName, "model: must be a table, got integer 3");
}

TEST(CaseErrors, MissingFields) {
  EXPECT_ERROR(kModel + kStart + kTarget, "t.toml: name: missing");
  EXPECT_ERROR(kName + kStart + kTarget, "t.toml: model: missing");
  EXPECT_ERROR(kName + kModel + kTarget, "t.toml: start: missing");
  EXPECT_ERROR(kName + "[model]\na = [1.333, 0.333, 0.5]\nl1 = 1\n" + kStart + kTarget, "model.l2: missing");
  EXPECT_ERROR(kValid + "[disturbance]\nterms = [{ kind = \"step\", value = 1 }]\n",
               "disturbance.terms[0].start: missing");
}

TEST(CaseErrors, InvalidValues) {
  EXPECT_ERROR(kName + "[model]\na = [0.1, 0.1, 0.5]\nl1 = 1\nl2 = 1\n" + kStart + kTarget, "t.toml: model: ");
  EXPECT_ERROR(kName + "[model]\na = [0.1, 0.1, 0.5]\nl1 = 1\nl2 = 1\n" + kStart + kTarget, "a1 a2 > a3^2");
  EXPECT_ERROR(kValid + "[fitness]\nbeta1 = -1\n", "t.toml: fitness.beta1: must be a finite number >= 0, got -1");
  EXPECT_ERROR(kValid + "[fitness]\neps0 = 0\n", "fitness.eps0: must be a finite number > 0, got 0");
  EXPECT_ERROR(kValid + "[integrator]\nrtol = 1e-8\n", "integrator.rtol: must be a number with 0 < rtol <= 1e-12");
  EXPECT_ERROR(kValid + "[integrator]\nsteps = -1\n", "integrator.steps: must be an integer >= 0");
  EXPECT_ERROR(kValid + "[controller]\nharmonics = 0\n",
               "controller.harmonics: must be an integer from 1 to 16, got 0");
  EXPECT_ERROR(kValid + "[controller]\nharmonics = 99\n",
               "controller.harmonics: must be an integer from 1 to 16, got 99");
  EXPECT_ERROR(kValid + "[controller]\nfixed = { phi7 = 0 }\n",
               "controller.fixed.phi7: no such parameter; allowed: w, A1..A4, phi1..phi4");
  EXPECT_ERROR(kValid + "[controller]\nbounds = { phi1 = [0, 1] }\n", "controller.bounds.phi1: is fixed");
  EXPECT_ERROR(kValid + "[controller]\nw = [0, 10]\n", "controller.w[0]: lower bound must be a finite number > 0");
  EXPECT_ERROR(kValid + "[controller]\namplitude = [5, -5]\n", "controller.amplitude: must have lo < hi");
  EXPECT_ERROR(kValid + "[observer]\nmargin = 1\n", "observer.margin: must be a finite number > 1");
  EXPECT_ERROR(kValid + "[paper]\nsolution = [4.57, 1, 2]\n", "paper.solution: must be an array of 9 numbers");
  EXPECT_ERROR(kValid + "[paper]\nsolution = [4.57, 1, 2, 3, 0, 0.5, 1, 2, 3]\n",
               "paper.solution: parameter 'phi1' is fixed");
  EXPECT_ERROR("name = \"a b\"\n" + kModel + kStart + kTarget, "t.toml: name: must be a non-empty id");
  EXPECT_ERROR("name = \"t\"\nnotes = [\"unlabelled\"]\n" + kModel + kStart + kTarget,
               "notes[0]: must start with \"ours:\" or \"paper:\"");
}

TEST(CaseErrors, ModelForms) {
  EXPECT_ERROR(kName +
                   "[model]\na = [1.333, 0.333, 0.5]\nl1 = 1\nl2 = 1\n"
                   "[model.link1]\nm = 1\nL = 1\nLc = 0.5\nI = 0.3\ninertia_about = \"com\"\n" +
                   kStart + kTarget,
               "t.toml: model: give either a = [a1, a2, a3] with l1, l2 or [model.link1] and [model.link2], not both");
  EXPECT_ERROR(kName + "[model]\n" + kStart + kTarget, "found neither");
  EXPECT_ERROR(kName + "[model.link1]\nm = 1\nL = 1\nLc = 0.5\nI = 0.3\ninertia_about = \"com\"\n" + kStart + kTarget,
               "model.link2: missing");
  EXPECT_ERROR(kName + "[model.link1]\nm = 1\nL = 1\nLc = 0.5\nI = 0.3\n" + kStart + kTarget,
               "model.link1.inertia_about: missing");
  EXPECT_ERROR(kName + "[model.link1]\nm = 1\nL = 1\nLc = 0.5\nI = 0.3\ninertia_about = \"tip\"\n",
               "model.link1.inertia_about: must be one of \"com\" | \"joint\", got \"tip\"");
}

TEST(CaseErrors, Targets) {
  EXPECT_ERROR(kName + kModel + kStart + "[target]\ntip = [3.0, 0.0]\nelbow = \"up\"\n",
               "t.toml: target.tip: tip (3, 0) is unreachable");
  EXPECT_ERROR(kName + kModel + kStart + "[target]\ntip = [1.0, 0.0]\n", "target.elbow: missing");
  EXPECT_ERROR(kName + kModel + kStart + "[target]\nq = [0, 0]\ntip = [1.0, 0.0]\n", "target: give either q");
  EXPECT_ERROR(kName + kModel + kStart + "[target]\ntip = [1.0, 0.0]\nelbow = \"left\"\n",
               "target.elbow: must be one of \"up\" | \"down\"");
}

TEST(CaseErrors, Disturbance) {
  EXPECT_ERROR(
      kValid + "[disturbance]\nterms = [{ kind = \"ramp\", value = 1 }]\n",
      "t.toml: disturbance.terms[0].kind: must be one of \"constant\" | \"step\" | \"sinusoid\", got \"ramp\"");
  EXPECT_ERROR(kValid + "[disturbance]\nterms = [3]\n", "disturbance.terms[0]: must be a table");
  EXPECT_ERROR(kValid + "[disturbance]\nterms = [{ kind = \"sinusoid\", amplitude = 1, omega = 2, value = 3 }]\n",
               "disturbance.terms[0].value: unknown key");
}

using testing::TempDir;

TEST(CaseErrors, SyntaxErrorNamesFileAndLine) {
  TempDir dir;
  const std::string path = dir.Write("broken.toml", "name = \"t\"\n[model]\na = [1, 2\n");
  try {
    LoadCase(path);
    FAIL() << "expected a CaseError";
  } catch (const CaseError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path + ":3:", 0), 0u) << message;
  }
}

TEST(CaseErrors, FileMessagesStartWithThePath) {
  TempDir dir;
  const std::string path = dir.Write("bad.toml", kValid + "[fitness]\nbeta1 = -1\n");
  try {
    LoadCase(path);
    FAIL() << "expected a CaseError";
  } catch (const CaseError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": fitness.beta1: must be a finite number >= 0, got -1");
  }
  EXPECT_THROW(LoadCase(dir.Write("x", "") + ".missing"), CaseError);
}

// ---- n-link chains ----

std::string Links(int n, const std::string& passive) {
  std::string t = "[model]\npassive = " + passive + "\n";
  for (int k = 0; k < n; ++k)
    t += "[[model.links]]\nm = 1.0\nL = 1.0\nLc = 0.5\nI = 0.3333333333333333\ninertia_about = \"joint\"\n";
  return t;
}
std::string AngleTable(int n, const char* table) {
  std::string t = std::string("[") + table + "]\nq = [";
  for (int k = 0; k < n; ++k) t += std::string(k ? ", " : "") + "0.1";
  return t + "]\n";
}
std::string ChainCase(int n, const std::string& passive) {
  return kName + Links(n, passive) + AngleTable(n, "start") + AngleTable(n, "target");
}

TEST(CaseFiles, ChainCases) {
  struct Expect {
    const char* name;
    int links;
    std::vector<int> passive;
    int free;  // w + 8 per active joint - the fixed phase
  };
  for (const Expect& e :
       {Expect{"three_link_passive_last", 3, {3}, 16}, Expect{"three_link_passive_middle", 3, {2}, 16},
        Expect{"three_link_passive_first", 3, {1}, 16}, Expect{"four_link_passive_third", 4, {3}, 24}}) {
    SCOPED_TRACE(e.name);
    const Case c = LoadCase(kCases + e.name + ".toml");
    ASSERT_EQ(c.links(), e.links);
    EXPECT_EQ(c.links(), e.links);
    EXPECT_EQ(c.model.passive, e.passive);
    EXPECT_EQ(c.start_q.size(), size_t(e.links));
    EXPECT_EQ(c.start_dq, std::vector<double>(e.links, 0.0));
    EXPECT_EQ(c.target_q.size(), size_t(e.links));
    EXPECT_EQ(c.beta, std::vector<double>(e.links, 1e-3));
    EXPECT_EQ(c.layout.num_free(), e.free);
    EXPECT_EQ(c.layout.active_joints(), c.model.active());
    // The first active joint's first phase is fixed at 0, as the paper fixes phi1.
    const auto& first_phase = c.layout.parameters()[1 + c.layout.harmonics()];
    EXPECT_FALSE(first_phase.free);
    EXPECT_EQ(first_phase.value, 0.0);
    // Uniform rods about the joint: mu_kk = 1/3 + (n - k - 1), mu_ik = 0.5 + (n - k - 1) for i < k.
    for (int k = 0; k < e.links; ++k) EXPECT_NEAR(c.model.mu[k][k], 1.0 / 3 + (e.links - k - 1), 1e-15);
    EXPECT_NEAR(c.model.mu[0][e.links - 1], 0.5, 1e-15);
  }
}

TEST(Case, ChainNamesParametersPerJointAndTakesBetaPerJoint) {
  const Case c = FromString(ChainCase(3, "[2]") +
                            "[controller]\nharmonics = 2\nbounds = { A3_2 = [-1, 1] }\n"
                            "[fitness]\nbeta = [1, 2, 3]\n");
  EXPECT_EQ(c.layout.free_names(),
            (std::vector<std::string>{"w", "A1_1", "A1_2", "phi1_2", "A3_1", "A3_2", "phi3_1", "phi3_2"}));
  EXPECT_EQ(c.layout.bounds().lower[5], -1.0);
  EXPECT_EQ(c.beta, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(FromString(ChainCase(3, "[2]") + "[fitness]\nbeta = 0.5\n").beta, std::vector<double>(3, 0.5));
  // Passive last with one active... joint 1 passive: the series drive joints 2 and 3.
  EXPECT_EQ(FromString(ChainCase(3, "[1]")).layout.active_joints(), (std::vector<int>{2, 3}));
}

// Two links as [[model.links]] with joint 2 passive are the paper's model: the same chain as its lumped form.
TEST(Case, TwoChainLinksWithJointTwoPassiveAreThePendubot) {
  const Case c = FromString(kName + Links(2, "[2]") + "[start]\nq = [0.0, 0.0]\n[target]\nq = [0.5, -1.0]\n");
  EXPECT_TRUE(c.model.IsPaperArm());
  EXPECT_NEAR(LumpedFromChain(c.model).a1, 1.0 / 3 + 1, 1e-15);
  EXPECT_NEAR(LumpedFromChain(c.model).a2, 1.0 / 3, 1e-15);
  EXPECT_NEAR(LumpedFromChain(c.model).a3, 0.5, 1e-15);
  EXPECT_EQ(c.target_q[1], -1.0);
  EXPECT_EQ(c.layout.free_names().size(), 8u);
  // Joint 1 passive instead: another two-link arm, not the paper's.
  EXPECT_FALSE(FromString(ChainCase(2, "[1]")).model.IsPaperArm());
}

TEST(CaseErrors, ChainModels) {
  EXPECT_ERROR(ChainCase(3, "[4]"), "t.toml: model.passive[0]: joint 4 does not exist; joints are numbered 1..3");
  EXPECT_ERROR(ChainCase(3, "[0]"), "model.passive[0]: joint 0 does not exist");
  EXPECT_ERROR(ChainCase(3, "[1, 2, 3]"),
               "t.toml: model: model field 'passive' names every joint; at least one must be active");
  EXPECT_ERROR(ChainCase(3, "[]"), "at least one joint");
  EXPECT_ERROR(ChainCase(3, "[2.0]"), "model.passive[0]: must be an integer joint number");
  EXPECT_ERROR(ChainCase(7, "[2]"), "t.toml: model.links: must list 2 to 6 links, got 7");
  EXPECT_ERROR(ChainCase(1, "[1]"), "t.toml: model.links: must list 2 to 6 links, got 1");
  EXPECT_ERROR(kName +
                   "[[model.links]]\nm = 1.0\nL = 1.0\nLc = 0.5\nI = 0.3\ninertia_about = \"joint\"\n"
                   "[[model.links]]\nm = 1.0\nL = 1.0\nLc = 0.0\nI = 0.0\ninertia_about = \"com\"\n" +
                   AngleTable(2, "start") + AngleTable(2, "target"),
               "model.passive: missing");
  EXPECT_ERROR(
      kName +
          "[model]\npassive = [1]\n[[model.links]]\nm = 1.0\nL = 1.0\nLc = 0.5\nI = 0.3\ninertia_about = \"joint\"\n"
          "[[model.links]]\nm = 1.0\nL = 1.0\nLc = 0.0\nI = 0.0\ninertia_about = \"com\"\n" +
          AngleTable(2, "start") + AngleTable(2, "target"),
      "not positive definite");
  EXPECT_ERROR(
      kName +
          "[model]\npassive = [2]\n[[model.links]]\nm = -1.0\nL = 1.0\nLc = 0.5\nI = 0.3\ninertia_about = \"joint\"\n"
          "[[model.links]]\nm = 1.0\nL = 1.0\nLc = 0.5\nI = 0.3\ninertia_about = \"joint\"\n",
      "t.toml: model.links[0].m: must be a finite number > 0, got -1");
  EXPECT_ERROR(kName + Links(3, "[2]") +
                   "[[model.links]]\nm = 1\nL = 1\nLc = 0.5\nI = 0.3\ninertia_about = \"joint\"\nmass = 1\n",
               "model.links[3].mass: unknown key");
  EXPECT_ERROR(kName + "[model]\nl1 = 1\n" + Links(3, "[2]").substr(8), "model.l1: not allowed with [[model.links]]");
  EXPECT_ERROR(kValid + "[model.x]\n", "unknown key");
  EXPECT_ERROR(kName + "[model]\na = [1.333, 0.333, 0.5]\nl1 = 1.0\nl2 = 1.0\npassive = [2]\n" + kStart + kTarget,
               "model.passive: only allowed with [[model.links]]");
  EXPECT_ERROR(kName + Links(3, "[2]") + AngleTable(2, "start") + AngleTable(3, "target"),
               "start.q: must be an array of 3 numbers");
  EXPECT_ERROR(kName + Links(3, "[2]") + AngleTable(3, "start") + "[target]\ntip = [1.0, 1.0]\nelbow = \"up\"\n",
               "target.tip: a tip target determines the angles of two links only (3 links leave 1 free)");
  EXPECT_ERROR(ChainCase(3, "[2]") + "[fitness]\nbeta1 = 0.1\n", "fitness.beta1: belongs to two links");
  EXPECT_ERROR(ChainCase(3, "[2]") + "[fitness]\nbeta = [1, 2]\n", "fitness.beta: must be an array of 3 numbers");
  EXPECT_ERROR(ChainCase(3, "[2]") + "[controller]\nfixed = { A2_1 = 0 }\n",
               "controller.fixed.A2_1: no such parameter; allowed: w, A1_1..A1_4, phi1_1..phi1_4, A3_1..A3_4");
  EXPECT_ERROR(ChainCase(3, "[2]") + "[observer]\ngain = 3\n",
               "observer: defined for the paper's arm only (two links, joint 2 passive");
}

}  // namespace
}  // namespace pendubench

namespace pendubench {
namespace {

// Two links, joint 1 passive, from rest: the angular momentum about the base stays zero, so q1(tf)
// follows q2(tf) along one curve (core/model.h, PassiveFirstReachableQ1).
const std::string kPassiveFirst =
    "name = \"t\"\n[model]\npassive = [1]\n"
    "[[model.links]]\nm = 1.0\nL = 1.0\nLc = 0.5\nI = 0.3333333333333333\ninertia_about = \"joint\"\n"
    "[[model.links]]\nm = 1.0\nL = 1.0\nLc = 0.5\nI = 0.3333333333333333\ninertia_about = \"joint\"\n"
    "[start]\nq = [0.0, 0.0]\n";

TEST(Reachability, APassiveFirstTwoLinkTargetOffTheMomentumCurveIsRefusedWithTheReachableQ1) {
  const Case probe = FromString(kPassiveFirst + "[target]\nq = [0.0, 0.0]\n");  // the start is reachable
  const double q1 = PassiveFirstReachableQ1(probe.model, 0.0, 0.0, 0.5);
  EXPECT_LT(q1, 0);  // joint 1 turns against joint 2
  const std::string message = ErrorOf(kPassiveFirst + "[target]\nq = [0.3, 0.5]\n");
  EXPECT_NE(message.find("t.toml: target: unreachable"), std::string::npos) << message;
  EXPECT_NE(message.find("the reachable q1 is " + FormatNumber(q1) + " rad"), std::string::npos) << message;
  // The reachable one loads, and so does a three-link arm with joint 1 passive (not integrable there).
  EXPECT_NO_THROW(FromString(kPassiveFirst + "[target]\nq = [" + FormatNumber(q1) + ", 0.5]\n"));
  EXPECT_NO_THROW(LoadCase(kCases + "three_link_passive_first.toml"));
}

// The law itself, against the reference: any torque on joint 2 ends on the curve.
TEST(Reachability, TheReferenceEndsOnTheMomentumCurveForAnyTorque) {
  const Case c = FromString(kPassiveFirst + "[target]\nq = [0.0, 0.0]\n");
  const SteeringProblem p(c);
  for (const std::vector<double>& theta : {std::vector<double>{3.0, 1.0, -2.0, 0.5, 1.5, 0.3, 2.0, 4.0},
                                           std::vector<double>{7.0, -4.0, 2.0, 3.0, -1.0, 5.0, 1.0, 0.2}}) {
    const TerminalReport r = p.Verify(theta);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_NEAR(r.q[0], PassiveFirstReachableQ1(c.model, 0.0, 0.0, r.q[1]), 1e-8);
    EXPECT_NEAR(p.AngularMomentum(testing::StateOf(r)), 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace pendubench
