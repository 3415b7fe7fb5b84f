#include "core/problem.h"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "core/tangent.h"

namespace pendubench {
namespace {

double Scalar(double v) { return v; }
template <int N>
double Scalar(const ceres::Jet<double, N>& v) {
  return v.a;
}

template <typename T>
bool FiniteState(const State<T>& x) {
  return std::isfinite(Scalar(x.q1)) && std::isfinite(Scalar(x.q2)) && std::isfinite(Scalar(x.dq1)) &&
         std::isfinite(Scalar(x.dq2));
}

}  // namespace

double TerminalReport::max_angle_error() const {
  double m = std::max(std::abs(err_q1), std::abs(err_q2));
  for (double e : err_q) m = std::max(m, std::abs(e));
  return m;
}
double TerminalReport::max_speed() const {
  double m = std::max(std::abs(x.dq1), std::abs(x.dq2));
  for (double v : dq) m = std::max(m, std::abs(v));
  return m;
}

SteeringProblem::SteeringProblem(Case c)
    : case_(std::move(c)),
      chain_(case_.chain ? std::shared_ptr<const ChainSteering>(MakeChainSteering(case_)) : nullptr),
      grid_(DefaultScheme{}, case_.integrator.resolved_steps(), case_.layout.harmonics()),
      fine_grid_(DefaultScheme{}, 2 * case_.integrator.resolved_steps(), case_.layout.harmonics()),
      sqrt_beta1_(std::sqrt(case_.beta1)),
      sqrt_beta2_(std::sqrt(case_.beta2)) {
  if (!chain_) {
    model_.emplace(case_.model);
    if (num_parameters() > 2 * kMaxHarmonics + 1) throw std::invalid_argument("too many free parameters");
  }
}

const PendubotModel& SteeringProblem::model() const {
  if (!model_) throw std::logic_error("SteeringProblem::model(): the case is an n-link chain, not the two-link model");
  return *model_;
}

void SteeringProblem::RequireTwoLink(const char* what) const {
  if (chain_) throw std::logic_error(std::string(what) + " is available for the two-link model only");
}

bool SteeringProblem::CheckTheta(std::span<const double> theta) const {
  if (static_cast<int>(theta.size()) != num_parameters()) return false;
  for (double v : theta)
    if (!std::isfinite(v)) return false;
  // w must stay positive: tf = 2 pi / w. Bounds keep it so; a caller outside them gets a failure.
  const ParameterSpec& w = layout().parameters()[0];
  return !w.free || theta[0] > 0;
}

Harmonics<double> SteeringProblem::HarmonicsOf(std::span<const double> theta) const {
  RequireTwoLink("HarmonicsOf (use layout().ExpandJoints)");
  return layout().Expand(theta.data());
}

bool SteeringProblem::Terminal(std::span<const double> theta, State<double>* x) const {
  RequireTwoLink("Terminal(State)");
  if (!CheckTheta(theta)) return false;
  *x = Rollout<DefaultScheme>(*model_, grid_, layout().Expand(theta.data()), case_.start);
  return FiniteState(*x);
}

double SteeringProblem::Fitness(std::span<const double> theta) const {
  if (chain_) return chain_->Fitness(theta);
  State<double> x;
  if (!Terminal(theta, &x)) return kFailureFitness;
  return FitnessFromState(x);
}

// eq. 19 from x(tf).
double SteeringProblem::FitnessFromState(const State<double>& x) const {
  if (!FiniteState(x)) return kFailureFitness;
  const double e1 = x.q1 - case_.target.q1, e2 = x.q2 - case_.target.q2;
  const double ft = model_->KineticEnergy(x) + case_.beta1 * e1 * e1 + case_.beta2 * e2 * e2;
  return std::isfinite(ft) ? std::min(ft, kFailureFitness) : kFailureFitness;
}

int SteeringProblem::batch_lanes() const { return SimdLanes(BestSimdPath()); }

void SteeringProblem::FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft) const {
  FitnessBatch(thetas, ft, BestSimdPath());
}

void SteeringProblem::FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft,
                                   SimdPath path) const {
  if (thetas.size() != ft.size()) return Problem::FitnessBatch(thetas, ft);
  if (chain_) return chain_->FitnessBatch(thetas, ft, path);
  // Chunks on the stack keep the call allocation-free; a point that fails CheckTheta rides in its
  // lane as a harmless zero-torque series and gets kFailureFitness.
  constexpr size_t kChunk = 32;
  Harmonics<double> h[kChunk];
  State<double> x[kChunk];
  bool valid[kChunk];
  for (size_t first = 0; first < thetas.size(); first += kChunk) {
    const size_t count = std::min(kChunk, thetas.size() - first);
    for (size_t i = 0; i < count; ++i) {
      valid[i] = CheckTheta(thetas[first + i]);
      h[i] = valid[i] ? layout().Expand(thetas[first + i].data()) : IdleSeries(grid_.harmonics());
    }
    BatchTerminalStates(path, *model_, grid_, std::span(h, count), case_.start, std::span(x, count));
    for (size_t i = 0; i < count; ++i) ft[first + i] = valid[i] ? FitnessFromState(x[i]) : kFailureFitness;
  }
}

// With M = R R^T (Cholesky, R lower triangular), E = 1/2 |R^T q'|^2, so |r|^2 = ft exactly.
template <typename T>
void SteeringProblem::ResidualsFromState(const State<T>& x, T* r) const {
  using std::cos;
  using std::sqrt;
  const T c2 = cos(x.q2);
  const T m11 = case_.model.a1 + case_.model.a2 + 2.0 * case_.model.a3 * c2;
  const T m12 = case_.model.a2 + case_.model.a3 * c2;
  const T l11 = sqrt(m11);
  const T l21 = m12 / l11;
  const T l22 = sqrt(case_.model.a2 - l21 * l21);
  r[0] = sqrt_beta1_ * (x.q1 - case_.target.q1);
  r[1] = sqrt_beta2_ * (x.q2 - case_.target.q2);
  r[2] = (l11 * x.dq1 + l21 * x.dq2) * M_SQRT1_2;
  r[3] = (l22 * x.dq2) * M_SQRT1_2;
}

bool SteeringProblem::Residuals(std::span<const double> theta, std::span<double> r) const {
  if (chain_) return chain_->Residuals(theta, r);
  State<double> x;
  if (r.size() != kNumResiduals) throw std::invalid_argument("Residuals: r must have 4 entries");
  if (!Terminal(theta, &x)) {
    std::fill(r.begin(), r.end(), std::nan(""));
    return false;
  }
  ResidualsFromState(x, r.data());
  return std::all_of(r.begin(), r.end(), [](double v) { return std::isfinite(v); });
}

bool SteeringProblem::SegmentEnd(std::span<const double> theta, const State<double>& start, int step_begin,
                                 int step_end, State<double>* end) const {
  RequireTwoLink("SegmentEnd");
  if (!CheckTheta(theta) || !FiniteState(start)) return false;
  *end = RolloutSteps<DefaultScheme>(*model_, grid_, layout().Expand(theta.data()), start, step_begin, step_end,
                                     [](int, double, const State<double>&, double) {});
  return FiniteState(*end);
}

bool SteeringProblem::SegmentJacobian(std::span<const double> theta, const State<double>& start, int step_begin,
                                      int step_end, State<double>* end, std::span<double> jacobian) const {
  RequireTwoLink("SegmentJacobian");
  const size_t n = num_parameters();
  if (jacobian.size() != 4 * (n + 4)) throw std::invalid_argument("SegmentJacobian: the Jacobian must be 4 x (n + 4)");
  const bool ok = CheckTheta(theta) && FiniteState(start) &&
                  TangentRollout(*model_, grid_, layout(), theta, start, true, step_begin, step_end, end, jacobian);
  if (!ok) {
    *end = {std::nan(""), std::nan(""), std::nan(""), std::nan("")};
    std::fill(jacobian.begin(), jacobian.end(), std::nan(""));
  }
  return ok;
}

bool SteeringProblem::Jacobian(std::span<const double> theta, std::span<double> r, std::span<double> jacobian) const {
  if (chain_) return chain_->Jacobian(theta, r, jacobian);
  const size_t n = num_parameters();
  if (r.size() != kNumResiduals || jacobian.size() != kNumResiduals * n)
    throw std::invalid_argument("Jacobian: r must have 4 entries and the Jacobian 4 x n");
  // x(tf) and dx/dtheta, then r = g(x) and dr/dtheta = dg/dx dx/dtheta (dg/dx by a Jet over x).
  State<double> x;
  double dx[4 * (2 * kMaxHarmonics + 1)];
  bool ok = CheckTheta(theta) && TangentRollout(*model_, grid_, layout(), theta, case_.start, false, 0, grid_.steps(),
                                                &x, std::span<double>(dx, 4 * n));
  if (ok) {
    using J4 = ceres::Jet<double, 4>;
    const State<J4> xj{J4(x.q1, 0), J4(x.q2, 1), J4(x.dq1, 2), J4(x.dq2, 3)};
    J4 rj[kNumResiduals];
    ResidualsFromState(xj, rj);
    for (int i = 0; i < kNumResiduals; ++i) {
      r[i] = rj[i].a;
      for (size_t j = 0; j < n; ++j) {
        double sum = 0;
        for (int k = 0; k < 4; ++k) sum += rj[i].v[k] * dx[k * n + j];
        jacobian[i * n + j] = sum;
      }
      ok = ok && std::isfinite(r[i]) && rj[i].v.allFinite();
    }
  }
  if (!ok) {
    std::fill(r.begin(), r.end(), std::nan(""));
    std::fill(jacobian.begin(), jacobian.end(), std::nan(""));
  }
  return ok;
}

double SteeringProblem::FitnessFromConstraints(std::span<const double> c) const {
  const State<double> x{c[0] + case_.target.q1, c[1] + case_.target.q2, c[2], c[3]};
  const double ft = model_->KineticEnergy(x) + case_.beta1 * c[0] * c[0] + case_.beta2 * c[1] * c[1];
  return std::isfinite(ft) ? std::min(ft, kFailureFitness) : kFailureFitness;
}

bool SteeringProblem::Constraints(std::span<const double> theta, std::span<double> c, double* fitness) const {
  if (chain_) return chain_->Constraints(theta, c, fitness);
  State<double> x;
  if (c.size() != kNumConstraints) throw std::invalid_argument("Constraints: c must have 4 entries");
  if (!Terminal(theta, &x)) {
    std::fill(c.begin(), c.end(), std::nan(""));
    if (fitness) *fitness = kFailureFitness;
    return false;
  }
  c[0] = x.q1 - case_.target.q1;
  c[1] = x.q2 - case_.target.q2;
  c[2] = x.dq1;
  c[3] = x.dq2;
  if (fitness) *fitness = FitnessFromConstraints(c);
  return true;
}

bool SteeringProblem::ConstraintJacobian(std::span<const double> theta, std::span<double> c, std::span<double> jacobian,
                                         double* fitness) const {
  if (chain_) return chain_->ConstraintJacobian(theta, c, jacobian, fitness);
  const size_t n = num_parameters();
  if (c.size() != kNumConstraints || jacobian.size() != kNumConstraints * n)
    throw std::invalid_argument("ConstraintJacobian: c must have 4 entries and the Jacobian 4 x n");
  // c = x(tf) - (qd, 0), so dc/dtheta is dx/dtheta itself.
  State<double> x;
  const bool ok = CheckTheta(theta) &&
                  TangentRollout(*model_, grid_, layout(), theta, case_.start, false, 0, grid_.steps(), &x, jacobian);
  if (ok) {
    c[0] = x.q1 - case_.target.q1;
    c[1] = x.q2 - case_.target.q2;
    c[2] = x.dq1;
    c[3] = x.dq2;
  }
  if (!ok) {
    std::fill(c.begin(), c.end(), std::nan(""));
    std::fill(jacobian.begin(), jacobian.end(), std::nan(""));
  }
  if (fitness) *fitness = ok ? FitnessFromConstraints(c) : kFailureFitness;
  return ok;
}

TerminalReport SteeringProblem::ReportFrom(const State<double>& x, std::span<const double> theta,
                                           const char* integrator) const {
  TerminalReport rep;
  rep.integrator = integrator;
  rep.x = x;
  const Harmonics<double> h = HarmonicsOf(theta);
  rep.tf_s = 2 * M_PI / h.w;
  // Over one full period the harmonics are orthogonal: integral of u^2 = tf/2 sum A_i^2.
  double sum_a2 = 0;
  for (int i = 0; i < h.d; ++i) sum_a2 += h.a[i] * h.a[i];
  rep.effort = 0.5 * rep.tf_s * sum_a2;
  // Peak |u| on a fine grid of the period (u is smooth, the grid resolves the highest harmonic).
  const int samples = 256 * h.d;
  for (int k = 0; k < samples; ++k) {
    const double th = 2 * M_PI * k / samples;
    double u = 0;
    for (int i = 0; i < h.d; ++i) u += h.a[i] * std::sin((i + 1) * th + h.phi[i]);
    rep.peak_torque_nm = std::max(rep.peak_torque_nm, std::abs(u));
  }
  rep.err_q1 = x.q1 - case_.target.q1;
  rep.err_q2 = x.q2 - case_.target.q2;
  rep.q = {x.q1, x.q2};
  rep.dq = {x.dq1, x.dq2};
  rep.err_q = {rep.err_q1, rep.err_q2};
  rep.energy = model_->KineticEnergy(x);
  rep.ft = rep.energy + case_.beta1 * rep.err_q1 * rep.err_q1 + case_.beta2 * rep.err_q2 * rep.err_q2;
  rep.ok = FiniteState(x) && std::isfinite(rep.ft);
  if (!rep.ok) rep.message = "non-finite terminal state";
  return rep;
}

TerminalReport SteeringProblem::Evaluate(std::span<const double> theta) const {
  if (chain_) return chain_->Evaluate(theta);
  State<double> x;
  if (!CheckTheta(theta)) {
    TerminalReport rep;
    rep.integrator = DefaultScheme::kName;
    rep.ft = kFailureFitness;
    rep.message = "theta has the wrong size, a non-finite entry, or w <= 0";
    return rep;
  }
  Terminal(theta, &x);
  TerminalReport rep = ReportFrom(x, theta, DefaultScheme::kName);
  if (!rep.ok) rep.ft = kFailureFitness;
  return rep;
}

double SteeringProblem::FastError(std::span<const double> theta) const {
  if (chain_) return std::numeric_limits<double>::quiet_NaN();  // checked for two-link models only
  State<double> coarse;
  if (!Terminal(theta, &coarse)) return std::numeric_limits<double>::infinity();
  const State<double> fine = Rollout<DefaultScheme>(*model_, fine_grid_, layout().Expand(theta.data()), case_.start);
  if (!FiniteState(fine)) return std::numeric_limits<double>::infinity();
  return std::max({std::abs(coarse.q1 - fine.q1), std::abs(coarse.q2 - fine.q2), std::abs(coarse.dq1 - fine.dq1),
                   std::abs(coarse.dq2 - fine.dq2)});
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

TerminalReport SteeringProblem::Verify(std::span<const double> theta, const ReferenceOptions& options) const {
  if (chain_) return chain_->Verify(theta, options);
  if (!CheckTheta(theta)) {
    TerminalReport rep;
    rep.integrator = "cvodes";
    rep.ft = kFailureFitness;
    rep.message = "theta has the wrong size, a non-finite entry, or w <= 0";
    return rep;
  }
  const ReferenceRun run = SimulateReference(*model_, HarmonicsOf(theta), case_.start, 0.0, 0.0, options);
  TerminalReport rep = ReportFrom(run.at_tf, theta, "cvodes");
  if (!run.ok) {
    rep.ok = false;
    rep.message = run.message;
  }
  if (!rep.ok) rep.ft = kFailureFitness;
  return rep;
}

std::vector<Sample> SteeringProblem::Trajectory(std::span<const double> theta, bool reference, double horizon_s,
                                                double sample_dt) const {
  RequireTwoLink("Trajectory (use chain()->Trajectory)");
  if (!CheckTheta(theta)) throw std::invalid_argument("theta has the wrong size, a non-finite entry, or w <= 0");
  const Harmonics<double> h = HarmonicsOf(theta);
  if (reference) {
    ReferenceRun run = SimulateReference(*model_, h, case_.start, horizon_s, sample_dt, reference_options());
    if (!run.ok) throw std::runtime_error("reference integration failed: " + run.message);
    return std::move(run.samples);
  }
  std::vector<Sample> out;
  out.reserve(grid_.steps() + 1);
  out.push_back({0.0, case_.start, FourierTorque(h, 0.0), 0, 0, 0});
  Rollout<DefaultScheme>(*model_, grid_, h, case_.start, [&](int, double t, const State<double>& x, double u) {
    out.push_back({t, x, u, 0, 0, 0});
  });
  return out;
}

// --- Capabilities: constraint structure, multiple-shooting segments, closed forms -----------------

std::vector<int> SteeringProblem::independent_constraints() const {
  if (chain_) return chain_->independent_constraints();
  if (std::abs(model_->AngularMomentum(case_.start)) <= 1e-12) return {0, 1, 3};
  return {0, 1, 2, 3};
}

std::vector<double> SteeringProblem::initial_state() const {
  const State<double>& x = case_.start;
  return {x.q1, x.q2, x.dq1, x.dq2};
}

std::vector<double> SteeringProblem::target_state() const { return {case_.target.q1, case_.target.q2, 0.0, 0.0}; }

bool SteeringProblem::Segment(std::span<const double> theta, std::span<const double> start, int step_begin,
                              int step_end, std::span<double> end, std::span<double> jacobian) const {
  if (start.size() != 4 || end.size() != 4) throw std::invalid_argument("Segment: states have 4 components");
  if (step_begin < 0 || step_begin > step_end || step_end > steps())
    throw std::invalid_argument("Segment: step range [" + std::to_string(step_begin) + ", " + std::to_string(step_end) +
                                ") outside [0, " + std::to_string(steps()) + "]");
  const State<double> x0{start[0], start[1], start[2], start[3]};
  State<double> x1;
  const bool ok = jacobian.empty() ? SegmentEnd(theta, x0, step_begin, step_end, &x1)
                                   : SegmentJacobian(theta, x0, step_begin, step_end, &x1, jacobian);
  end[0] = x1.q1;
  end[1] = x1.q2;
  end[2] = x1.dq1;
  end[3] = x1.dq2;
  return ok;
}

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
