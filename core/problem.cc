#include "core/problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "core/format.h"

namespace pendubench {

double TerminalReport::max_angle_error() const {
  double m = 0;
  for (double e : err_q) m = std::max(m, std::abs(e));
  return m;
}
double TerminalReport::max_speed() const {
  double m = 0;
  for (double v : dq) m = std::max(m, std::abs(v));
  return m;
}

SteeringProblem::SteeringProblem(Case c) : SteeringProblem(std::move(c), BestSimdPath()) {}

SteeringProblem::SteeringProblem(Case c, SimdPath tangent_path) : SteeringProblem(c, tangent_path, ChooseFidelity(c)) {}

SteeringProblem::SteeringProblem(Case c, SimdPath tangent_path, FidelityChoice fidelity)
    : case_(std::move(c)), tangent_path_(tangent_path), fidelity_(std::move(fidelity)) {
  case_.integrator.steps = fidelity_.steps;
  impl_ = MakeChainSteering(case_, tangent_path);
}

std::unique_ptr<const Problem> SteeringProblem::Refined() const {
  const int steps = 2 * fidelity_.steps;
  if (!fidelity_.automatic || steps > fidelity::kMaxRefinedSteps ||
      static_cast<long long>(steps) * case_.layout.harmonics() > IntegratorSettings::kMaxStepsTimesHarmonics)
    return nullptr;
  FidelityChoice finer = fidelity_;
  finer.steps = steps;
  ++finer.refinements;
  return std::make_unique<SteeringProblem>(case_, tangent_path_, finer);
}

int SteeringProblem::batch_lanes() const { return SimdLanes(BestSimdPath()); }

void SteeringProblem::FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft) const {
  FitnessBatch(thetas, ft, BestSimdPath());
}

void SteeringProblem::FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft,
                                   SimdPath path) const {
  if (thetas.size() != ft.size()) return Problem::FitnessBatch(thetas, ft);
  impl_->FitnessBatch(thetas, ft, path);
}

void SteeringProblem::ConstraintsBatch(std::span<const std::vector<double>> thetas, std::span<double> c,
                                       std::span<double> ft) const {
  ConstraintsBatch(thetas, c, ft, BestSimdPath());
}

void SteeringProblem::ConstraintsBatch(std::span<const std::vector<double>> thetas, std::span<double> c,
                                       std::span<double> ft, SimdPath path) const {
  impl_->ConstraintsBatch(thetas, c, ft, path);
}

ReferenceOptions SteeringProblem::reference_options() const {
  ReferenceOptions o;
  o.rtol = case_.integrator.rtol;
  o.atol = case_.integrator.atol;
  return o;
}

TerminalReport SteeringProblem::Verify(std::span<const double> theta) const {
  if (case_.verify_closed_loop) return VerifyClosedLoop(theta);
  const VerificationSettings pair = VerificationPair(reference_options());
  TerminalReport rep = Verify(theta, pair.reported);
  if (!rep.ok) return rep;
  const TerminalReport second = Verify(theta, pair.check);
  rep.ft_check = second.ok ? second.ft : kFailureFitness;
  return rep;
}

// The run's verification where the case asks for it ([verification] closed_loop): the closed loop
// at tf under the case's disturbance, observer and true arm, by the verification pair (Adams-
// Moulton reported, Runge-Kutta-Fehlberg 7(8) the check) at the same observer gain. A failure of
// either is the report's status, never an exception.
TerminalReport SteeringProblem::VerifyClosedLoop(std::span<const double> theta) const {
  TerminalReport fast = Evaluate(theta);
  if (fast.q.empty()) return fast;  // a bad theta: Evaluate says why
  ClosedLoopOptions options;
  options.observer = case_.observer.enabled;
  options.horizon_s = fast.tf_s;
  options.sample_dt = 0;
  const VerificationSettings pair = VerificationPair(reference_options());
  try {
    options.method = pair.reported.method;
    const ClosedLoopRun reported = SimulateClosedLoop(theta, options);
    TerminalReport rep = reported.at_tf;
    rep.integrator = "cvodes closed loop";
    options.method = pair.check.method;
    if (reported.observer) options.gain = reported.gain;
    try {
      rep.ft_check = SimulateClosedLoop(theta, options).at_tf.ft;
    } catch (const std::runtime_error&) {
      rep.ft_check = kFailureFitness;
    }
    return rep;
  } catch (const std::runtime_error& e) {
    fast.ok = false;
    fast.integrator = "cvodes closed loop";
    fast.ft = kFailureFitness;
    fast.message = e.what();
    return fast;
  }
}

// --- The closed loop of Case C ---------------------------------------------------------------------

namespace {

template <int N>
double ChainEnergyOf(const ChainParams& p, std::span<const double> x) {
  const ChainModel<N> model(p);
  ChainState<double, N> s;
  for (int j = 0; j < N; ++j) {
    s.q[j] = x[j];
    s.dq[j] = x[N + j];
  }
  return model.KineticEnergy(s);
}

// The kinetic energy of the chain p in the state x = (q, q').
double ChainEnergy(const ChainParams& p, std::span<const double> x) {
  switch (p.links) {
    case 2: return ChainEnergyOf<2>(p, x);
    case 3: return ChainEnergyOf<3>(p, x);
    case 4: return ChainEnergyOf<4>(p, x);
    case 5: return ChainEnergyOf<5>(p, x);
    case 6: return ChainEnergyOf<6>(p, x);
    default: throw std::invalid_argument("chain must have 2 to " + std::to_string(kMaxLinks) + " links");
  }
}

}  // namespace

SteeringProblem::ClosedLoopRun SteeringProblem::SimulateClosedLoop(std::span<const double> theta,
                                                                   const ClosedLoopOptions& options) const {
  const bool paper_arm = case_.model.IsPaperArm();
  if (!paper_arm && options.observer)
    throw std::invalid_argument(
        "the closed loop with the disturbance observer is the paper's arm's only (two links, "
        "joint 2 passive: eqs. 20-22); this arm has " +
        std::to_string(links()) + " links");
  if (!paper_arm && options.disturbance && options.disturbance_override == nullptr && !case_.disturbance.empty())
    throw std::invalid_argument("the case's [disturbance] is the paper's arm's only");
  if (paper_arm && options.disturbed_joint != 1)
    throw std::invalid_argument("the paper's arm's closed loop takes the disturbance at joint 1 only (d1), got joint " +
                                std::to_string(options.disturbed_joint));
  if (options.plant_override != nullptr &&
      (options.plant_override->links != case_.model.links || options.plant_override->passive != case_.model.passive))
    throw std::invalid_argument("closed loop: the true arm must have the case's links and passive joints");
  const TerminalReport fast = Evaluate(theta);  // checks theta; tf, peak torque and effort are theta's
  if (fast.q.empty()) throw std::invalid_argument("theta: " + fast.message);
  const Disturbance& disturbance =
      options.disturbance_override != nullptr ? *options.disturbance_override : case_.disturbance;
  ReferenceOptions ref = reference_options();
  ref.method = options.method;
  const int n = links();
  ClosedLoopRun out;
  out.horizon_s = options.horizon_s > 0 ? options.horizon_s : case_.horizon_s > 0 ? case_.horizon_s : fast.tf_s;
  out.disturbance = options.disturbance && !disturbance.empty();
  out.observer = options.observer;
  out.mismatch = options.mismatch && (options.plant_override != nullptr || case_.has_mismatch());
  // The true arm: the given one, or the case's [mismatch] of the lumped parameters (paper's arm).
  ChainParams truth = case_.model;
  if (options.plant_override != nullptr) {
    truth = *options.plant_override;
  } else if (paper_arm) {
    ModelParams p = LumpedFromChain(case_.model);
    p.a1 *= 1 + case_.mismatch[0];
    p.a2 *= 1 + case_.mismatch[1];
    p.a3 *= 1 + case_.mismatch[2];
    truth = ChainFromLumped(p);
  }
  if (!out.mismatch) truth = case_.model;

  std::vector<double> at_tf, at_end;
  if (paper_arm) {
    const PendubotModel arm(LumpedFromChain(case_.model));
    const Harmonics<double> h = case_.layout.Expand(theta.data());
    const State<double> start{case_.start_q[0], case_.start_q[1], case_.start_dq[0], case_.start_dq[1]};
    if (out.observer) {
      if (options.gain) {
        out.gain = *options.gain;
        out.gain_from = "given";
      } else if (case_.observer.gain) {
        out.gain = *case_.observer.gain;
        out.gain_from = "case file observer.gain";
      } else {
        out.gain = ObserverGainByRule(arm, h, start, out.horizon_s, case_.observer.margin, ref);
        out.gain_from =
            "rule c = " + FormatNumber(case_.observer.margin, NumberStyle::kGeneral, 6) + " a3 max abs(q2')";
      }
    }
    const PendubotModel plant(LumpedFromChain(truth));
    const ReferenceRun run = pendubench::SimulateClosedLoop(
        arm, h, start, out.disturbance ? disturbance : Disturbance{}, out.observer ? out.gain : 0.0, out.horizon_s,
        options.sample_dt, ref, out.mismatch ? &plant : nullptr, case_.observer.estimate_d2);
    if (!run.ok) throw std::runtime_error("closed loop: the reference failed: " + run.message);
    at_tf = {run.at_tf.q1, run.at_tf.q2, run.at_tf.dq1, run.at_tf.dq2};
    at_end = {run.at_end.q1, run.at_end.q2, run.at_end.dq1, run.at_end.dq2};
    out.samples = run.samples;
  } else {
    const JointHarmonics<double> h = case_.layout.ExpandJoints(theta.data());
    std::vector<double> x0 = case_.start_q;
    x0.insert(x0.end(), case_.start_dq.begin(), case_.start_dq.end());
    const ChainReferenceRun run =
        SimulateChainClosedLoop(truth, h, x0, out.disturbance ? disturbance : Disturbance{}, options.disturbed_joint,
                                out.horizon_s, options.sample_dt, ref);
    if (!run.ok) throw std::runtime_error("closed loop: the reference failed: " + run.message);
    at_tf = run.at_tf;
    at_end = run.at_end;
    out.samples = run.samples;
  }
  auto report = [&](const std::vector<double>& x) {
    TerminalReport r = fast;
    r.integrator = "cvodes";
    r.q.assign(x.begin(), x.begin() + n);
    r.dq.assign(x.begin() + n, x.end());
    r.err_q.resize(n);
    for (int j = 0; j < n; ++j) r.err_q[j] = x[j] - case_.target_q[j];
    r.energy = ChainEnergy(truth, x);  // the energy of the arm that moved
    r.ft = r.energy;
    for (int j = 0; j < n; ++j) r.ft += case_.beta[j] * r.err_q[j] * r.err_q[j];
    r.ft_check = std::numeric_limits<double>::quiet_NaN();
    r.ok = std::isfinite(r.ft);
    r.message = r.ok ? "" : "non-finite state";
    return r;
  };
  out.at_tf = report(at_tf);
  out.at_horizon = report(at_end);
  for (const Sample& s : out.samples)
    if (s.t >= fast.tf_s - 1e-12)
      for (int j = 0; j < n; ++j)
        out.max_angle_error_after_tf = std::max(out.max_angle_error_after_tf, std::abs(s.q[j] - case_.target_q[j]));
  return out;
}

// --- Closed forms -----------------------------------------------------------------------------------

double SteeringProblem::Effort(std::span<const double> theta, std::span<double> gradient) const {
  const std::vector<double> full = layout().FullValues(theta);
  const int d = layout().harmonics();
  const std::vector<int>& free = layout().free_positions();
  const double w = full[0];
  // Amplitudes sit at 1 + 2 d s + i for series s, harmonic i (one series for the two-link model).
  auto is_amplitude = [d](int p) { return p > 0 && (p - 1) % (2 * d) < d; };
  double sum_a2 = 0;
  for (int p = 1; p < static_cast<int>(full.size()); ++p)
    if (is_amplitude(p)) sum_a2 += full[p] * full[p];
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (size_t j = 0; j < free.size() && !gradient.empty(); ++j) {
    const int p = free[j];
    if (p == 0)
      gradient[j] = -M_PI * sum_a2 / (w * w);
    else if (is_amplitude(p))
      gradient[j] = 2 * M_PI * full[p] / w;
  }
  return M_PI * sum_a2 / w;
}

double SteeringProblem::Duration(std::span<const double> theta, std::span<double> gradient) const {
  const std::vector<double> full = layout().FullValues(theta);
  const std::vector<int>& free = layout().free_positions();
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (size_t j = 0; j < free.size() && !gradient.empty(); ++j)
    if (free[j] == 0) gradient[j] = -2 * M_PI / (full[0] * full[0]);
  return 2 * M_PI / full[0];
}

}  // namespace pendubench
