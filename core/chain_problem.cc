#include "core/chain_problem.h"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/rollout.h"

namespace pendubench {
namespace {

// The one Jet width of the chain's derivatives: more directions are taken in passes (forward mode
// is exact per direction). One width keeps the five chain sizes' share of the build small.
constexpr int kChainJetWidth = 8;
constexpr int kTwoLinkSegmentJetWidth = 12;

struct NoVisit {
  template <typename T, typename X, typename Tau>
  void operator()(int, const T&, const X&, const Tau&) const {}
};

// Stack room for the largest layout of N links: w and one series of kMaxHarmonics per active joint
// (at most N - 1 of them).
template <int N>
constexpr int kMaxChainParameters = 1 + 2 * kMaxHarmonics*(N - 1 < kMaxActiveJoints ? N - 1 : kMaxActiveJoints);

template <int N>
class ChainSteeringOf final : public ChainSteering {
 public:
  using X = ChainState<double, N>;

  ChainSteeringOf(const Case& c, SimdPath tangent_path)
      : case_(c),
        tangent_path_(tangent_path),
        model_(c.model),
        grid_(DefaultScheme{}, c.integrator.resolved_steps(), c.layout.harmonics()),
        fine_grid_(DefaultScheme{}, 2 * c.integrator.resolved_steps(), c.layout.harmonics()) {
    if (!SimdPathSupported(tangent_path_))
      throw std::invalid_argument(std::string("chain: this CPU or build cannot run the ") + ToString(tangent_path_) +
                                  " path");
    if (case_.layout.num_series() != static_cast<int>(case_.model.active().size()) ||
        case_.layout.active_joints() != case_.model.active())
      throw std::invalid_argument("chain: the controller needs one series per active joint");
    if (case_.start_q.size() != N || case_.start_dq.size() != N || case_.target_q.size() != N || case_.beta.size() != N)
      throw std::invalid_argument("chain: start, target and beta need one entry per joint");
    for (int j = 0; j < N; ++j) {
      start_.q[j] = case_.start_q[j];
      start_.dq[j] = case_.start_dq[j];
      sqrt_beta_[j] = std::sqrt(case_.beta[j]);
    }
  }

  int links() const override { return N; }
  int steps() const override { return grid_.steps(); }

  std::vector<int> independent_constraints() const override {
    std::vector<int> rows;
    const bool at_rest_momentum = std::abs(model_.AngularMomentum(start_)) <= 1e-12;
    for (int i = 0; i < 2 * N; ++i)
      if (!(at_rest_momentum && i == N)) rows.push_back(i);
    return rows;
  }

  bool CheckTheta(std::span<const double> theta) const {
    if (static_cast<int>(theta.size()) != case_.layout.num_free()) return false;
    for (double v : theta)
      if (!std::isfinite(v)) return false;
    return !case_.layout.parameters()[0].free || theta[0] > 0;
  }

  static bool Finite(const X& x) {
    for (int j = 0; j < N; ++j)
      if (!std::isfinite(x.q[j]) || !std::isfinite(x.dq[j])) return false;
    return true;
  }

  bool TerminalState(std::span<const double> theta, X* x) const {
    if (!CheckTheta(theta)) return false;
    *x = ChainRolloutSteps<DefaultScheme>(model_, grid_, case_.layout.ExpandJoints(theta.data()), start_, 0,
                                          grid_.steps(), NoVisit{});
    return Finite(*x);
  }

  bool Terminal(std::span<const double> theta, std::span<double> out) const override {
    X x;
    if (out.size() != 2 * N) throw std::invalid_argument("Terminal: x must have 2 n entries");
    const bool ok = TerminalState(theta, &x);
    for (int j = 0; j < N; ++j) {
      out[j] = x.q[j];
      out[N + j] = x.dq[j];
    }
    return ok;
  }

  double FitnessOf(const X& x) const {
    double ft = model_.KineticEnergy(x);
    for (int j = 0; j < N; ++j) {
      const double e = x.q[j] - case_.target_q[j];
      ft += case_.beta[j] * e * e;
    }
    return std::isfinite(ft) ? std::min(ft, Problem::kFailureFitness) : Problem::kFailureFitness;
  }

  double Fitness(std::span<const double> theta) const override {
    X x;
    return TerminalState(theta, &x) ? FitnessOf(x) : Problem::kFailureFitness;
  }

  void FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft, SimdPath path) const override {
    if (ft.size() != thetas.size()) throw std::invalid_argument("FitnessBatch: one ft per point");
    if (path == SimdPath::kScalar) {
      for (size_t i = 0; i < thetas.size(); ++i) ft[i] = Fitness(thetas[i]);
      return;
    }
    ForEachTerminalState(thetas, path,
                         [&](size_t i, const X* x) { ft[i] = x ? FitnessOf(*x) : Problem::kFailureFitness; });
  }

  void ConstraintsBatch(std::span<const std::vector<double>> thetas, std::span<double> c, std::span<double> ft,
                        SimdPath path) const override {
    if (ft.size() != thetas.size() || c.size() != 2 * N * thetas.size())
      throw std::invalid_argument("ConstraintsBatch: one ft and 2 n constraints per point");
    const auto of = [&](size_t i) { return c.subspan(2 * N * i, 2 * N); };
    if (path == SimdPath::kScalar) {
      for (size_t i = 0; i < thetas.size(); ++i) Constraints(thetas[i], of(i), &ft[i]);
      return;
    }
    ForEachTerminalState(thetas, path, [&](size_t i, const X* x) {
      if (x) {
        ConstraintsOf(*x, of(i));
      } else {
        std::fill(of(i).begin(), of(i).end(), std::nan(""));
      }
      ft[i] = x ? FitnessOf(*x) : Problem::kFailureFitness;
    });
  }

  // f(i, x) for every point i with its terminal state from SIMD lanes on path, x null where the
  // point fails (CheckTheta or a non-finite state), as TerminalState decides. Chunks on the stack
  // keep the call allocation-free; a point that fails CheckTheta rides in its lane as a harmless
  // zero-torque series.
  template <typename F>
  void ForEachTerminalState(std::span<const std::vector<double>> thetas, SimdPath path, F&& f) const {
    constexpr size_t kChunk = 16;
    JointHarmonics<double> h[kChunk];
    X x[kChunk];
    bool valid[kChunk];
    for (size_t first = 0; first < thetas.size(); first += kChunk) {
      const size_t count = std::min(kChunk, thetas.size() - first);
      for (size_t i = 0; i < count; ++i) {
        valid[i] = CheckTheta(thetas[first + i]);
        if (valid[i]) {
          h[i] = case_.layout.ExpandJoints(thetas[first + i].data());
        } else {
          h[i] = JointHarmonics<double>{};
          h[i].joints = case_.layout.num_series();
          for (int s = 0; s < h[i].joints; ++s) h[i].joint[s] = IdleSeries(grid_.harmonics());
        }
      }
      BatchTerminalStates<N>(path, model_, grid_, std::span(h, count), start_, std::span(x, count));
      for (size_t i = 0; i < count; ++i) f(first + i, valid[i] && Finite(x[i]) ? &x[i] : nullptr);
    }
  }

  // r = (sqrt(beta_j) (q_j - q_jd), E's roots (ChainModel::EnergyRoots)): |r|^2 = ft.
  template <typename T>
  void ResidualsFromState(const ChainState<T, N>& x, T* r) const {
    for (int j = 0; j < N; ++j) r[j] = sqrt_beta_[j] * (x.q[j] - case_.target_q[j]);
    model_.EnergyRoots(x, r + N);
  }

  bool Residuals(std::span<const double> theta, std::span<double> r) const override {
    if (r.size() != 2 * N) throw std::invalid_argument("Residuals: r must have 2 n entries");
    X x;
    if (!TerminalState(theta, &x)) {
      std::fill(r.begin(), r.end(), std::nan(""));
      return false;
    }
    ResidualsFromState(x, r.data());
    return std::all_of(r.begin(), r.end(), [](double v) { return std::isfinite(v); });
  }

  // The state after steps [step_begin, step_end) from x0 and its derivatives, 2N x dirs row-major,
  // dirs = n (theta) or n + 2N (theta, then the start's q and q'), in passes of W directions.
  template <int W>
  bool TangentPasses(std::span<const double> theta, const X& x0, bool with_start, int step_begin, int step_end, X* x,
                     std::span<double> dx) const {
    using J = ceres::Jet<double, W>;
    const int n = static_cast<int>(theta.size()), dirs = n + (with_start ? 2 * N : 0);
    J th[kMaxChainParameters<N>];
    for (int first = 0; first < dirs; first += W) {
      const int count = std::min(W, dirs - first);
      auto seeded = [&](double value, int direction) {
        return direction >= first && direction < first + count ? J(value, direction - first) : J(value);
      };
      for (int j = 0; j < n; ++j) th[j] = seeded(theta[j], j);
      ChainState<J, N> xj0;
      for (int j = 0; j < N; ++j) {
        xj0.q[j] = with_start ? seeded(x0.q[j], n + j) : J(x0.q[j]);
        xj0.dq[j] = with_start ? seeded(x0.dq[j], n + N + j) : J(x0.dq[j]);
      }
      const ChainState<J, N> xj = ChainRolloutSteps<DefaultScheme>(model_, grid_, case_.layout.ExpandJoints(th), xj0,
                                                                   step_begin, step_end, NoVisit{});
      for (int i = 0; i < 2 * N; ++i) {
        const J& v = i < N ? xj.q[i] : xj.dq[i - N];
        if (!std::isfinite(v.a) || !v.v.allFinite()) return false;
        for (int j = 0; j < count; ++j) dx[static_cast<size_t>(i) * dirs + first + j] = v.v[j];
      }
      for (int j = 0; j < N; ++j) {
        x->q[j] = xj.q[j].a;
        x->dq[j] = xj.dq[j].a;
      }
    }
    return true;
  }
  // Forward mode is exact per direction, so the passes join without approximation and the width
  // changes only the time. On a SIMD path the same rollout over tangent lanes (BatchTangentStates,
  // one direction per lane, equal to the Jets to the bit); on the scalar path Jets of
  // kChainJetWidth in general, for two links the wider pass that takes the paper layout's
  // multiple-shooting segment (7 + 4 directions) at once.
  bool Tangent(std::span<const double> theta, const X& x0, bool with_start, int step_begin, int step_end, X* x,
               std::span<double> dx) const {
    const int n = static_cast<int>(theta.size()), dirs = n + (with_start ? 2 * N : 0);
    if (tangent_path_ != SimdPath::kScalar) {
      Seeded th[kMaxChainParameters<N>];
      for (int j = 0; j < n; ++j) th[j] = Seeded(theta[j], j);
      ChainState<Seeded, N> s0;
      for (int j = 0; j < N; ++j) {
        s0.q[j] = with_start ? Seeded(x0.q[j], n + j) : Seeded(x0.q[j]);
        s0.dq[j] = with_start ? Seeded(x0.dq[j], n + N + j) : Seeded(x0.dq[j]);
      }
      return BatchTangentStates<N>(tangent_path_, model_, grid_, case_.layout.ExpandJoints(th), s0, dirs, step_begin,
                                   step_end, x, dx.first(static_cast<size_t>(2 * N) * dirs));
    }
    if constexpr (N == 2)
      if (dirs > kChainJetWidth && dirs <= kTwoLinkSegmentJetWidth)
        return TangentPasses<kTwoLinkSegmentJetWidth>(theta, x0, with_start, step_begin, step_end, x, dx);
    return TangentPasses<kChainJetWidth>(theta, x0, with_start, step_begin, step_end, x, dx);
  }
  bool Tangent(std::span<const double> theta, X* x, std::span<double> dx) const {
    return Tangent(theta, start_, false, 0, grid_.steps(), x, dx);
  }

  // ---- ShootingSegments: the chain's state (q, q'), 2N numbers ----
  int state_size() const override { return 2 * N; }
  std::vector<double> initial_state() const override { return Flat(start_); }
  std::vector<double> target_state() const override {
    std::vector<double> t(case_.target_q);
    t.resize(2 * N, 0.0);
    return t;
  }
  std::vector<int> terminal_rows() const override { return independent_constraints(); }
  bool Segment(std::span<const double> theta, std::span<const double> start, int step_begin, int step_end,
               std::span<double> end, std::span<double> jacobian) const override {
    if (start.size() != 2 * N || end.size() != 2 * N)
      throw std::invalid_argument("Segment: states have 2 n = " + std::to_string(2 * N) + " components");
    if (step_begin < 0 || step_begin > step_end || step_end > steps())
      throw std::invalid_argument("Segment: step range [" + std::to_string(step_begin) + ", " +
                                  std::to_string(step_end) + ") outside [0, " + std::to_string(steps()) + "]");
    if (!jacobian.empty() && jacobian.size() != 2 * N * (theta.size() + 2 * N))
      throw std::invalid_argument("Segment: the Jacobian must be 2 n x (parameters + 2 n)");
    const X x0 = Unflat(start);
    X x1;
    bool ok = CheckTheta(theta) && Finite(x0);
    if (ok && jacobian.empty()) {
      x1 = ChainRolloutSteps<DefaultScheme>(model_, grid_, case_.layout.ExpandJoints(theta.data()), x0, step_begin,
                                            step_end, NoVisit{});
      ok = Finite(x1);
    } else if (ok) {
      ok = Tangent(theta, x0, true, step_begin, step_end, &x1, jacobian);
    }
    if (!ok) {
      std::fill(end.begin(), end.end(), std::nan(""));
      std::fill(jacobian.begin(), jacobian.end(), std::nan(""));
      return false;
    }
    for (int j = 0; j < N; ++j) {
      end[j] = x1.q[j];
      end[N + j] = x1.dq[j];
    }
    return true;
  }

  bool Jacobian(std::span<const double> theta, std::span<double> r, std::span<double> jacobian) const override {
    const size_t n = theta.size();
    if (r.size() != 2 * N || jacobian.size() != 2 * N * n)
      throw std::invalid_argument("Jacobian: r must have 2 n entries and the Jacobian 2 n x parameters");
    X x;
    double dx[2 * N * kMaxChainParameters<N>];
    bool ok = CheckTheta(theta) && Tangent(theta, &x, std::span<double>(dx, 2 * N * n));
    if (ok) {
      // r = g(x): dr/dtheta = dg/dx dx/dtheta, dg/dx by a Jet over the 2N state entries.
      using JS = ceres::Jet<double, 2 * N>;
      ChainState<JS, N> xs;
      for (int j = 0; j < N; ++j) {
        xs.q[j] = JS(x.q[j], j);
        xs.dq[j] = JS(x.dq[j], N + j);
      }
      JS rj[2 * N];
      ResidualsFromState(xs, rj);
      for (int i = 0; i < 2 * N; ++i) {
        r[i] = rj[i].a;
        ok = ok && std::isfinite(r[i]) && rj[i].v.allFinite();
        for (size_t j = 0; j < n; ++j) {
          double sum = 0;
          for (int k = 0; k < 2 * N; ++k) sum += rj[i].v[k] * dx[k * n + j];
          jacobian[i * n + j] = sum;
        }
      }
    }
    if (!ok) {
      std::fill(r.begin(), r.end(), std::nan(""));
      std::fill(jacobian.begin(), jacobian.end(), std::nan(""));
    }
    return ok;
  }

  void ConstraintsOf(const X& x, std::span<double> c) const {
    for (int j = 0; j < N; ++j) {
      c[j] = x.q[j] - case_.target_q[j];
      c[N + j] = x.dq[j];
    }
  }

  bool Constraints(std::span<const double> theta, std::span<double> c, double* fitness) const override {
    if (c.size() != 2 * N) throw std::invalid_argument("Constraints: c must have 2 n entries");
    X x;
    const bool ok = TerminalState(theta, &x);
    if (ok)
      ConstraintsOf(x, c);
    else
      std::fill(c.begin(), c.end(), std::nan(""));
    if (fitness) *fitness = ok ? FitnessOf(x) : Problem::kFailureFitness;
    return ok;
  }

  bool ConstraintJacobian(std::span<const double> theta, std::span<double> c, std::span<double> jacobian,
                          double* fitness) const override {
    if (c.size() != 2 * N || jacobian.size() != 2 * N * theta.size())
      throw std::invalid_argument("ConstraintJacobian: c must have 2 n entries and the Jacobian 2 n x parameters");
    X x;
    // The values from the double rollout, so that c and ft equal Constraints' to the bit.
    const bool ok = CheckTheta(theta) && Tangent(theta, &x, jacobian) && TerminalState(theta, &x);
    if (ok) {
      ConstraintsOf(x, c);
    } else {
      std::fill(c.begin(), c.end(), std::nan(""));
      std::fill(jacobian.begin(), jacobian.end(), std::nan(""));
    }
    if (fitness) *fitness = ok ? FitnessOf(x) : Problem::kFailureFitness;
    return ok;
  }

  double FastError(std::span<const double> theta) const override {
    X coarse;
    if (!TerminalState(theta, &coarse)) return std::numeric_limits<double>::infinity();
    const X fine = ChainRolloutSteps<DefaultScheme>(model_, fine_grid_, case_.layout.ExpandJoints(theta.data()), start_,
                                                    0, fine_grid_.steps(), NoVisit{});
    if (!Finite(fine)) return std::numeric_limits<double>::infinity();
    double e = 0;
    for (int j = 0; j < N; ++j)
      e = std::max({e, std::abs(coarse.q[j] - fine.q[j]), std::abs(coarse.dq[j] - fine.dq[j])});
    return e;
  }

  TerminalReport ReportFrom(const X& x, std::span<const double> theta, const char* integrator) const {
    TerminalReport rep;
    rep.integrator = integrator;
    const JointHarmonics<double> h = case_.layout.ExpandJoints(theta.data());
    rep.tf_s = 2 * M_PI / h.joint[0].w;
    for (int s = 0; s < h.joints; ++s) {
      const Harmonics<double>& hs = h.joint[s];
      double sum_a2 = 0;
      for (int i = 0; i < hs.d; ++i) sum_a2 += hs.a[i] * hs.a[i];
      rep.effort += 0.5 * rep.tf_s * sum_a2;  // harmonics are orthogonal over one period
      const int samples = 256 * hs.d;
      for (int k = 0; k < samples; ++k) {
        const double th = 2 * M_PI * k / samples;
        double u = 0;
        for (int i = 0; i < hs.d; ++i) u += hs.a[i] * std::sin((i + 1) * th + hs.phi[i]);
        rep.peak_torque_nm = std::max(rep.peak_torque_nm, std::abs(u));
      }
    }
    rep.q.assign(x.q.begin(), x.q.end());
    rep.dq.assign(x.dq.begin(), x.dq.end());
    rep.err_q.resize(N);
    for (int j = 0; j < N; ++j) rep.err_q[j] = x.q[j] - case_.target_q[j];
    rep.energy = model_.KineticEnergy(x);
    rep.ft = rep.energy;
    for (int j = 0; j < N; ++j) rep.ft += case_.beta[j] * rep.err_q[j] * rep.err_q[j];
    rep.ok = Finite(x) && std::isfinite(rep.ft);
    if (!rep.ok) {
      rep.message = "non-finite terminal state";
      rep.ft = Problem::kFailureFitness;
    }
    return rep;
  }

  static TerminalReport BadTheta(const char* integrator) {
    TerminalReport rep;
    rep.integrator = integrator;
    rep.ft = Problem::kFailureFitness;
    rep.message = "theta has the wrong size, a non-finite entry, or w <= 0";
    return rep;
  }

  TerminalReport Evaluate(std::span<const double> theta) const override {
    if (!CheckTheta(theta)) return BadTheta(DefaultScheme::kName);
    X x;
    TerminalState(theta, &x);
    return ReportFrom(x, theta, DefaultScheme::kName);
  }

  TerminalReport Verify(std::span<const double> theta, const ReferenceOptions& options) const override {
    const char* integrator = options.method == ReferenceMethod::kRungeKutta78 ? "rk78" : "cvodes";
    if (!CheckTheta(theta)) return BadTheta(integrator);
    const std::vector<double> x0 = Flat(start_);
    const ChainReferenceRun run =
        SimulateChainReference(case_.model, case_.layout.ExpandJoints(theta.data()), x0, 0.0, 0.0, options);
    X x;
    for (int j = 0; j < N; ++j) {
      x.q[j] = run.ok ? run.at_tf[j] : std::nan("");
      x.dq[j] = run.ok ? run.at_tf[N + j] : std::nan("");
    }
    TerminalReport rep = ReportFrom(x, theta, integrator);
    if (!run.ok) {
      rep.ok = false;
      rep.message = run.message;
      rep.ft = Problem::kFailureFitness;
    }
    return rep;
  }

  static std::vector<double> Flat(const X& x) {
    std::vector<double> v(x.q.begin(), x.q.end());
    v.insert(v.end(), x.dq.begin(), x.dq.end());
    return v;
  }
  static X Unflat(std::span<const double> v) {
    if (v.size() != 2 * N) throw std::invalid_argument("chain state must have 2 n entries");
    X x;
    for (int j = 0; j < N; ++j) {
      x.q[j] = v[j];
      x.dq[j] = v[N + j];
    }
    return x;
  }
  double KineticEnergy(std::span<const double> x) const override { return model_.KineticEnergy(Unflat(x)); }
  double AngularMomentum(std::span<const double> x) const override { return model_.AngularMomentum(Unflat(x)); }

  std::vector<Sample> Trajectory(std::span<const double> theta, bool reference, double horizon_s, double sample_dt,
                                 const ReferenceOptions& options) const override {
    if (!CheckTheta(theta)) throw std::invalid_argument("theta has the wrong size, a non-finite entry, or w <= 0");
    const JointHarmonics<double> h = case_.layout.ExpandJoints(theta.data());
    if (reference) {
      ChainReferenceRun run = SimulateChainReference(case_.model, h, Flat(start_), horizon_s, sample_dt, options);
      if (!run.ok) throw std::runtime_error("reference integration failed: " + run.message);
      return std::move(run.samples);
    }
    std::vector<Sample> out;
    out.reserve(grid_.steps() + 1);
    auto push = [&](double t, const X& x, const std::array<double, N>& tau) {
      Sample s;
      s.t = t;
      s.q.assign(x.q.begin(), x.q.end());
      s.dq.assign(x.dq.begin(), x.dq.end());
      s.tau.assign(tau.begin(), tau.end());
      out.push_back(std::move(s));
    };
    std::array<double, N> tau0{};
    for (int s = 0, j = 0; j < N; ++j)
      if (model_.active(j)) tau0[j] = FourierTorque(h.joint[s++], 0.0);
    push(0.0, start_, tau0);
    ChainRolloutSteps<DefaultScheme>(
        model_, grid_, h, start_, 0, grid_.steps(),
        [&](int, double t, const X& x, const std::array<double, N>& tau) { push(t, x, tau); });
    return out;
  }

 private:
  Case case_;
  SimdPath tangent_path_;  // of the Jacobians and segments
  ChainModel<N> model_;
  TimeGrid grid_;
  TimeGrid fine_grid_;  // twice the steps, for FastError
  X start_;
  double sqrt_beta_[N];
};

}  // namespace

std::unique_ptr<const ChainSteering> MakeChainSteering(const Case& c, SimdPath tangent_path) {
  switch (c.model.links) {
    case 2: return std::make_unique<ChainSteeringOf<2>>(c, tangent_path);
    case 3: return std::make_unique<ChainSteeringOf<3>>(c, tangent_path);
    case 4: return std::make_unique<ChainSteeringOf<4>>(c, tangent_path);
    case 5: return std::make_unique<ChainSteeringOf<5>>(c, tangent_path);
    case 6: return std::make_unique<ChainSteeringOf<6>>(c, tangent_path);
    default: throw std::invalid_argument("chain must have 2 to " + std::to_string(kMaxLinks) + " links");
  }
}

}  // namespace pendubench
