// A Case: everything that defines one steering problem, loaded from a TOML case file
// (experiments/cases/*.toml) and validated once. Immutable after loading.
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/fourier.h"
#include "core/model.h"
#include "core/toml_view.h"

namespace pendubench {

// One additive term of the joint-1 disturbance d1(t), N m. Zero before start_s.
struct DisturbanceTerm {
  enum class Kind { kConstant, kStep, kSinusoid };
  Kind kind = Kind::kConstant;
  double value = 0;        // constant and step: the level
  double amplitude = 0;    // sinusoid: amplitude * sin(omega t + phase)
  double omega_rad_s = 0;  // sinusoid
  double phase_rad = 0;    // sinusoid
  double start_s = 0;      // the term is zero for t < start_s (for a step: the step time)
};

struct Disturbance {
  std::vector<DisturbanceTerm> terms;  // empty: no disturbance
  double operator()(double t) const { return At(t, t); }
  // d1(t) with a term counted as started when its start_s <= started_by_s. An integrator stepping
  // over [a, b) passes started_by_s = a, so a step at b stays off inside the segment (the one-sided
  // value it must see) and a step at a is on.
  double At(double t, double started_by_s) const;
  bool empty() const { return terms.empty(); }
};

// The nonlinear disturbance observer of eqs. 20-22.
struct ObserverSettings {
  bool enabled = false;        // the case has an [observer] section: the closed loop runs with it on
  std::optional<double> gain;  // c; unset: c = margin * a3 * max|q2'| over the nominal trajectory
  double margin = 2.0;         // for the rule c > a3 max|q2'|
  // components = 2: both estimates of eq. 21 (d_hat2 converges to d2 = 0 but moves on the way);
  // 1: d_hat2 held at zero, as the paper has it (d2 is zero), only d_hat1 estimated.
  bool estimate_d2 = true;
};

struct IntegratorSettings {
  int steps = 0;        // fixed steps of the fast scheme (DefaultScheme, core/rollout.h: the
                        // 8th-order RK of DOP853) over [0, tf]; 0: chosen by the project
                        // (ChooseFidelity, core/fidelity.h), which SteeringProblem then writes here
  double rtol = 1e-12;  // CVODES reference: relative tolerance (at most 1e-12 for verification)
  double atol = 1e-14;  // CVODES reference: absolute tolerance
  // The base fidelity: the first rung of the automatic choice and the unit of cost (a rollout at
  // k times these steps counts k base rollouts). On Case A its terminal error against the reference
  // is at most 1e-8 (results/performance/README.md).
  static constexpr int kBaseSteps = 80;
  // Load-time limits: the torque table holds steps x stage nodes x 2 D doubles (about 40 MB at the
  // product's limit) and a rollout's time grows with steps.
  static constexpr int kMaxSteps = 100000;
  static constexpr long long kMaxStepsTimesHarmonics = 200000;
  int resolved_steps() const { return steps > 0 ? steps : kBaseSteps; }
};

struct Case {
  std::string name;                // short id, e.g. "case_a"
  std::string title;               // one line for reports
  std::string source;              // file it came from ("<inline>" for suite-generated cases)
  std::vector<std::string> notes;  // assumptions, each labelled as ours or the paper's

  // The arm: a planar chain of n = 2..kMaxLinks links and its passive joints. The paper's Pendubot
  // is n = 2 with joint 2 passive, its lumped (a1, a2, a3) the chain's mu (ChainFromLumped); every
  // form of [model] loads into this one representation.
  ChainParams model;
  std::vector<double> start_q, start_dq;  // q(0), q'(0): n each, rad and rad/s
  std::vector<double> target_q;           // qd, n angles; a tip target is resolved to angles at load time
  int links() const { return model.links; }

  ControllerLayout layout = ControllerLayout::Paper(4);
  std::vector<double> beta;  // eq. 19's weights, one per joint (beta1, beta2 for two links)
  double eps0 = 1e-10;       // stop and success threshold on ft
  IntegratorSettings integrator;

  // Case C: the joint-1 disturbance and the observer of eqs. 20-22, both defined for the paper's arm
  // (two links, joint 2 passive); a case with another model that gives them is refused at load.
  Disturbance disturbance;
  ObserverSettings observer;
  // Model mismatch: the true arm's lumped parameters are the nominal ones times (1 + r) for
  // r = (a1, a2, a3) relative errors; the controller and the observer stay designed on the nominal
  // model, the closed loop integrates the true one. All zero: no mismatch.
  std::array<double, 3> mismatch{0, 0, 0};
  // [verification] closed_loop: a run's verification (run contract, confirmed target stop, Python's
  // verify) is the closed loop at tf under the disturbance, observer and mismatch above, not the
  // nominal reference. Requires one of them.
  bool verify_closed_loop = false;
  bool has_mismatch() const { return mismatch[0] != 0 || mismatch[1] != 0 || mismatch[2] != 0; }
  double horizon_s = 0;  // simulated horizon for closed-loop reports; 0: tf only

  std::optional<std::vector<double>> paper_solution;  // full (w, A1..AD, phi1..phiD), as printed
  std::optional<double> paper_tf_s;                   // the paper's stated control time
};

// Loads and validates a case file. Throws CaseError whose message starts with "FILE: key: ",
// says what is wrong and what is allowed.
Case LoadCase(const std::string& path);
// The same from an already-parsed table; `source` names its file in messages and `key` its dotted
// key there ("" for a case file; e.g. "cases[0].inline" for a case inside a suite).
Case ParseCase(const toml::table& table, const std::string& source, const std::string& key = "");

using CaseError = InputError;

// Why the case's target cannot be reached, or "" when nothing rules it out. Two links with joint 1
// passive from rest: q1(tf) is fixed by q2(tf) (PassiveFirstReachableQ1), and a target is refused
// when the least ft of any terminal state at rest on that curve (to first order around qd2) exceeds
// eps0; the message names the reachable q1. With three or more links and joint 1 passive the
// momentum law is not integrable (q1 depends on the path, not only its end): no target is refused.
std::string UnreachableTarget(const Case& c);

}  // namespace pendubench
