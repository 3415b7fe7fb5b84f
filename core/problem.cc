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

SteeringProblem::SteeringProblem(Case c) : case_(std::move(c)), impl_(MakeChainSteering(case_)) {}

int SteeringProblem::batch_lanes() const { return SimdLanes(BestSimdPath()); }

void SteeringProblem::FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft) const {
  FitnessBatch(thetas, ft, BestSimdPath());
}

void SteeringProblem::FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft,
                                   SimdPath path) const {
  if (thetas.size() != ft.size()) return Problem::FitnessBatch(thetas, ft);
  impl_->FitnessBatch(thetas, ft, path);
}

ReferenceOptions SteeringProblem::reference_options() const {
  ReferenceOptions o;
  o.rtol = case_.integrator.rtol;
  o.atol = case_.integrator.atol;
  return o;
}

TerminalReport SteeringProblem::Verify(std::span<const double> theta) const {
  TerminalReport rep = Verify(theta, reference_options());
  if (!rep.ok) return rep;
  ReferenceOptions check = reference_options();
  check.method = ReferenceMethod::kAdams;
  const TerminalReport second = Verify(theta, check);
  rep.ft_check = second.ok ? second.ft : kFailureFitness;
  return rep;
}

// --- The closed loop of Case C ---------------------------------------------------------------------

SteeringProblem::ClosedLoopRun SteeringProblem::SimulateClosedLoop(std::span<const double> theta,
                                                                   const ClosedLoopOptions& options) const {
  if (!case_.model.IsPaperArm())
    throw std::invalid_argument(
        "the closed loop with the disturbance observer is the paper's arm's only (two links, "
        "joint 2 passive: eqs. 20-22); this arm has " +
        std::to_string(links()) + " links");
  const TerminalReport fast = Evaluate(theta);  // checks theta; tf, peak torque and effort are theta's
  if (fast.q.empty()) throw std::invalid_argument("theta: " + fast.message);
  const PendubotModel arm(LumpedFromChain(case_.model));
  const Harmonics<double> h = case_.layout.Expand(theta.data());
  const State<double> start{case_.start_q[0], case_.start_q[1], case_.start_dq[0], case_.start_dq[1]};
  const ReferenceOptions ref = reference_options();
  ClosedLoopRun out;
  out.horizon_s = options.horizon_s > 0 ? options.horizon_s : case_.horizon_s > 0 ? case_.horizon_s : fast.tf_s;
  out.disturbance = options.disturbance && !case_.disturbance.empty();
  out.observer = options.observer;
  if (out.observer) {
    if (options.gain) {
      out.gain = *options.gain;
      out.gain_from = "given";
    } else if (case_.observer.gain) {
      out.gain = *case_.observer.gain;
      out.gain_from = "case file observer.gain";
    } else {
      out.gain = ObserverGainByRule(arm, h, start, out.horizon_s, case_.observer.margin, ref);
      out.gain_from = "rule c = " + FormatNumber(case_.observer.margin, NumberStyle::kGeneral, 6) + " a3 max abs(q2')";
    }
  }
  out.mismatch = options.mismatch && case_.has_mismatch();
  ModelParams truth = LumpedFromChain(case_.model);
  truth.a1 *= 1 + case_.mismatch[0];
  truth.a2 *= 1 + case_.mismatch[1];
  truth.a3 *= 1 + case_.mismatch[2];
  const PendubotModel plant(truth);
  const ReferenceRun run = pendubench::SimulateClosedLoop(
      arm, h, start, out.disturbance ? case_.disturbance : Disturbance{}, out.observer ? out.gain : 0.0, out.horizon_s,
      options.sample_dt, ref, out.mismatch ? &plant : nullptr);
  if (!run.ok) throw std::runtime_error("closed loop: the reference failed: " + run.message);
  auto report = [&](const State<double>& x) {
    TerminalReport r = fast;
    r.integrator = "cvodes";
    r.q = {x.q1, x.q2};
    r.dq = {x.dq1, x.dq2};
    r.err_q = {x.q1 - case_.target_q[0], x.q2 - case_.target_q[1]};
    r.energy = (out.mismatch ? plant : arm).KineticEnergy(x);  // the energy of the arm that moved
    r.ft = r.energy;
    for (int j = 0; j < 2; ++j) r.ft += case_.beta[j] * r.err_q[j] * r.err_q[j];
    r.ft_check = std::numeric_limits<double>::quiet_NaN();
    r.ok = std::isfinite(r.ft);
    r.message = r.ok ? "" : "non-finite state";
    return r;
  };
  out.at_tf = report(run.at_tf);
  out.at_horizon = report(run.at_end);
  for (const Sample& s : run.samples)
    if (s.t >= fast.tf_s - 1e-12)
      for (int j = 0; j < 2; ++j)
        out.max_angle_error_after_tf = std::max(out.max_angle_error_after_tf, std::abs(s.q[j] - case_.target_q[j]));
  out.samples = run.samples;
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
