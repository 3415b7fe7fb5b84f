// The reference integrators: SUNDIALS CVODES (BDF or Adams-Moulton, Newton iterations with a
// dense direct linear solver) and Boost.Odeint's Runge-Kutta-Fehlberg 7(8), behind one marching
// loop. Every discontinuity of the right-hand side (the torque cut at tf, eq. 9, a torque
// interpolant's knots, the start of each disturbance term) is a segment boundary: the engine stops
// there exactly and restarts, so no step straddles a jump and the error control stays honest at
// rtol = 1e-12.
#include "core/reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

// odeint's steppers hold fixed-size stage arrays that their copy constructors copy before the first
// step fills them; GCC flags that copy when the controller is built (a false positive for arrays
// that are always written before they are read).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <boost/numeric/odeint.hpp>
#pragma GCC diagnostic pop
#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace pendubench {
namespace {

namespace odeint = boost::numeric::odeint;

// Two times closer than this are the same sample (k * sample_dt landing on tf, or on the end).
constexpr double kSameTimeS = 1e-12;
// A guard against a sample_dt so small that the sample vector alone would exhaust memory.
constexpr double kMaxSamples = 5e7;

// ---------------------------------------------------------------------------------------------
// RAII owners for the SUNDIALS objects. Destruction runs in reverse declaration order inside
// Integrate(): CVODES memory, linear solver, matrix, vector, and the context last.
struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<_generic_N_Vector, VectorDeleter>;
using MatrixPtr = std::unique_ptr<_generic_SUNMatrix, MatrixDeleter>;
using LinearSolverPtr = std::unique_ptr<_generic_SUNLinearSolver, LinearSolverDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

// CVodeGetReturnFlagName returns a malloc'd string that the caller owns.
std::string FlagName(long flag) {
  char* name = CVodeGetReturnFlagName(flag);
  if (name == nullptr) return "flag " + std::to_string(flag);
  std::string out(name);
  std::free(name);
  return out;
}

// u(t) of eqs. 16-17 without the cut at tf: the segment decides which side of tf applies.
double HarmonicSum(const Harmonics<double>& h, double t) {
  double u = 0.0;
  for (int i = 0; i < h.d; ++i) u += h.a[i] * std::sin(double(i + 1) * h.w * t + h.phi[i]);
  return u;
}

bool Finite(const State<double>& x) {
  return std::isfinite(x.q1) && std::isfinite(x.q2) && std::isfinite(x.dq1) && std::isfinite(x.dq2);
}

// Everything the right-hand side needs. The segment fields change at every re-initialisation.
struct Problem {
  const PendubotModel* model = nullptr;  // the model the controller and the observer are designed on
  const PendubotModel* plant = nullptr;  // the true arm (model mismatch); null: model
  const Harmonics<double>* h = nullptr;
  // Instead of h: any torque on [0, tf_s) with the times where it jumps (SimulateReferenceTorque).
  const std::function<double(double)>* torque = nullptr;
  double tf_s = 0;
  const std::vector<double>* torque_breaks = nullptr;
  const Disturbance* disturbance = nullptr;  // null: none
  double observer_gain = 0;                  // c; <= 0: observer off and z not integrated
  bool estimate_d2 = true;                   // false: d_hat2 held at zero, z2 constant
  bool observer_on() const { return observer_gain > 0; }
  int size() const { return observer_on() ? 6 : 4; }

  // Per segment [t_a, t_b].
  bool torque_on = true;  // the segment lies before tf (eq. 9)
  double segment_start_s = 0;

  std::string last_error;  // CVODES's own message for the latest failure
};

// Observer quantities at one point (eqs. 20-22): d_hat = z + p(q'), p(q') = c (q1', q1' + q2').
struct ObserverValues {
  double d_hat1 = 0, d_hat2 = 0;
  double p1 = 0, p2 = 0;
};
// With estimate_d2 false, d_hat2 is zero whatever z2.
ObserverValues Observe(double c, const State<double>& x, double z1, double z2, bool estimate_d2) {
  ObserverValues o;
  o.p1 = c * x.dq1;
  o.p2 = c * (x.dq1 + x.dq2);
  o.d_hat1 = z1 + o.p1;
  o.d_hat2 = estimate_d2 ? z2 + o.p2 : 0.0;
  return o;
}

// The controller torque (open loop u, or u - d_hat1 of eq. 22) and d1 on the current segment.
struct Forces {
  double tau1 = 0, d1 = 0;
  ObserverValues obs;
};
Forces EvalForces(const Problem& pr, double t, const State<double>& x, double z1, double z2, bool torque_on,
                  double active_from_s) {
  Forces f;
  const double u = !torque_on ? 0.0 : pr.torque != nullptr ? (*pr.torque)(t) : HarmonicSum(*pr.h, t);
  // Breakpoints are merged within kSameTimeS: a start that close to the segment's left end counts.
  if (pr.disturbance != nullptr) f.d1 = pr.disturbance->At(t, active_from_s + kSameTimeS);
  if (pr.observer_on()) {
    f.obs = Observe(pr.observer_gain, x, z1, z2, pr.estimate_d2);
    f.tau1 = u - f.obs.d_hat1;  // eq. 22, also after tf where u = 0
  } else {
    f.tau1 = u;
  }
  return f;
}

// Right-hand sides take plain arrays: CVODES reaches them through CvodesRhs, the Runge-Kutta
// engine directly. Nonzero return: not finite (recoverable; the engine retries smaller steps).
using PlainRhs = int (*)(double t, const double* y, double* ydot, void* user_data);

int Rhs(double t, const double* yv, double* dv, void* user_data) {
  const Problem& pr = *static_cast<const Problem*>(user_data);
  const State<double> x{yv[0], yv[1], yv[2], yv[3]};
  const double z1 = pr.observer_on() ? yv[4] : 0.0;
  const double z2 = pr.observer_on() ? yv[5] : 0.0;
  const Forces f = EvalForces(pr, t, x, z1, z2, pr.torque_on, pr.segment_start_s);

  // Plant: M q'' + H = (tau1 + d1, 0) (eq. 1).
  const State<double> dx = (pr.plant ? pr.plant : pr.model)->Derivative(x, f.tau1 + f.d1);
  dv[0] = dx.q1;
  dv[1] = dx.q2;
  dv[2] = dx.dq1;
  dv[3] = dx.dq2;
  bool finite = Finite(dx);

  if (pr.observer_on()) {
    // z' = -G z + G (H - tau - p), G = c [[1, 0], [1, 1]] M^-1 (eq. 21), tau = (tau1, 0) the torque
    // actually applied: z' = G (H - tau - d_hat). With the plant above, d/dt d_hat = G (d - d_hat).
    // With d_hat2 held at zero only z1's row is integrated, with d_hat2 = 0 in r2.
    const double c = pr.observer_gain;
    const auto m = pr.model->Inertia(x.q2);
    const auto hc = pr.model->Coriolis(x);
    const double r1 = hc[0] - f.tau1 - f.obs.p1 - z1;  // (H - tau - p) - z
    const double r2 = pr.estimate_d2 ? hc[1] - f.obs.p2 - z2 : hc[1];
    const double inv_det = 1.0 / (m[0] * m[2] - m[1] * m[1]);
    const double s1 = (m[2] * r1 - m[1] * r2) * inv_det;  // M^-1 r
    const double s2 = (m[0] * r2 - m[1] * r1) * inv_det;
    dv[4] = c * s1;
    dv[5] = pr.estimate_d2 ? c * (s1 + s2) : 0.0;
    finite = finite && std::isfinite(dv[4]) && std::isfinite(dv[5]);
  }
  // Recoverable: CVODES retries with a smaller step, then reports a named RHS failure.
  return finite ? 0 : 1;
}

// eh_data is the run's last_error string.
void ErrorHandler(int error_code, const char* module, const char* function, char* msg, void* eh_data) {
  // Keep CVODES quiet on stderr; the message travels back in the run's message instead.
  try {
    *static_cast<std::string*>(eh_data) = std::string(function ? function : "") + ": " + (msg ? msg : "");
  } catch (...) {
  }
}

std::string Describe(const char* call, long flag, double t, const std::string& last_error) {
  std::ostringstream os;
  os.precision(17);
  os << "CVODES " << call << " returned " << FlagName(flag) << " at t = " << t << " s";
  if (!last_error.empty()) os << " (" << last_error << ")";
  return os.str();
}

// Sorts and drops entries within kSameTimeS of an earlier one; the earlier (or a pinned) value wins.
void SortUnique(std::vector<double>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end(), [](double a, double b) { return std::abs(a - b) <= kSameTimeS; }), v.end());
}

// The ascending, duplicate-free sample times: k * sample_dt from 0 (none when sample_dt <= 0), plus
// tf and the end. A grid time within kSameTimeS of a breakpoint is moved onto it, so no CVode call
// asks for a tout a rounding error past a restart, and tf is sampled once.
std::vector<double> SampleTimes(double tf, double t_end, double sample_dt, const std::vector<double>& breaks) {
  std::vector<double> times;
  if (sample_dt > 0) {
    for (long k = 0;; ++k) {
      const double t = double(k) * sample_dt;
      if (t > t_end + kSameTimeS) break;
      times.push_back(t);
    }
  }
  for (double& t : times) {
    for (double b : breaks) {
      if (std::abs(t - b) <= kSameTimeS) t = b;
    }
  }
  times.push_back(tf);
  times.push_back(t_end);
  SortUnique(times);
  return times;
}

// ---------------------------------------------------------------------------------------------
// The engines. Both integrate y' = rhs(t, y) segment by segment: Restart(t_a, t_b) begins a
// segment at the current state (a force may jump at t_a; the engine must not step past t_b) and
// Advance(tout) integrates to tout inside it, landing exactly. Work is counted per segment.
class Engine {
 public:
  virtual ~Engine() = default;
  virtual int size() const = 0;  // the state's components
  virtual const double* y() const = 0;
  // "" or the failure's message.
  virtual std::string Restart(double t_a, double t_b) = 0;
  // Integrates from the current time to tout (<= t_b) with at most `budget` steps in this segment;
  // *segment_steps is the segment's count after the call. "" or the failure's message.
  virtual std::string Advance(double tout, long budget, long* segment_steps) = 0;
};

// CVODES: BDF or Adams-Moulton, Newton iterations with a dense direct linear solver, rtol and atol,
// its messages routed to *last_error. Destruction runs in reverse declaration order: CVODES memory,
// linear solver, matrix, vector, and the context last.
class CvodesEngine final : public Engine {
 public:
  // Set-up; on failure error() says why.
  CvodesEngine(const std::vector<double>& y0, PlainRhs rhs, void* user_data, std::string* last_error,
               const ReferenceOptions& options)
      : user_{rhs, user_data}, last_error_(last_error) {
    const auto n = static_cast<sunindextype>(y0.size());
    SUNContext raw_ctx = nullptr;
    if (SUNContext_Create(nullptr, &raw_ctx) != 0 || raw_ctx == nullptr) {
      error_ = "SUNContext_Create failed";
      return;
    }
    ctx_.reset(raw_ctx);
    y_.reset(N_VNew_Serial(n, ctx_.get()));
    a_.reset(y_ ? SUNDenseMatrix(n, n, ctx_.get()) : nullptr);
    ls_.reset(a_ ? SUNLinSol_Dense(y_.get(), a_.get(), ctx_.get()) : nullptr);
    mem_.reset(ls_ ? CVodeCreate(options.method == ReferenceMethod::kAdams ? CV_ADAMS : CV_BDF, ctx_.get()) : nullptr);
    if (!mem_) {
      error_ = "SUNDIALS allocation failed";
      return;
    }
    std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(y_.get()));
    void* mem = mem_.get();
    auto ok = [&](const char* call, int flag) {  // false (and mem released) on the first failure
      if (flag == CV_SUCCESS) return true;
      error_ = Describe(call, flag, 0.0, *last_error_);
      mem_.reset();
      return false;
    };
    if (!ok("CVodeSetErrHandlerFn", CVodeSetErrHandlerFn(mem, ErrorHandler, last_error))) return;
    if (!ok("CVodeInit", CVodeInit(mem, &CvodesRhs, 0.0, y_.get()))) return;
    if (!ok("CVodeSStolerances", CVodeSStolerances(mem, options.rtol, options.atol))) return;
    if (!ok("CVodeSetUserData", CVodeSetUserData(mem, &user_))) return;
    ok("CVodeSetLinearSolver", CVodeSetLinearSolver(mem, ls_.get(), a_.get()));
  }
  const std::string& error() const { return error_; }
  bool ready() const { return mem_ != nullptr; }
  int size() const override { return static_cast<int>(N_VGetLength(y_.get())); }
  const double* y() const override { return N_VGetArrayPointer(y_.get()); }

  std::string Restart(double t_a, double t_b) override {
    void* mem = mem_.get();
    if (t_a > 0.0) {
      const int flag = CVodeReInit(mem, t_a, y_.get());
      if (flag != CV_SUCCESS) return Describe("CVodeReInit", flag, t_a, *last_error_);
    }
    t_ = t_a;
    const int flag = CVodeSetStopTime(mem, t_b);
    if (flag != CV_SUCCESS) return Describe("CVodeSetStopTime", flag, t_a, *last_error_);
    return "";
  }

  std::string Advance(double tout, long budget, long* segment_steps) override {
    void* mem = mem_.get();
    if (*segment_steps >= budget)
      return Describe("CVode", CV_TOO_MUCH_WORK, t_, *last_error_) + ": the step budget (max_steps) is used up";
    // CVODES's limit applies per CVode call; the budget is what the horizon has left.
    int flag = CVodeSetMaxNumSteps(mem, budget - *segment_steps);
    if (flag != CV_SUCCESS) return Describe("CVodeSetMaxNumSteps", flag, t_, *last_error_);
    last_error_->clear();
    flag = CVode(mem, tout, y_.get(), &t_, CV_NORMAL);
    if (flag < 0) return Describe("CVode", flag, t_, *last_error_);
    CVodeGetNumSteps(mem, segment_steps);  // restarts from zero at every CVodeReInit
    return "";
  }

 private:
  struct User {
    PlainRhs rhs;
    void* data;
  };
  static int CvodesRhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    const User& u = *static_cast<const User*>(user);
    return u.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), u.data);
  }
  User user_;
  std::string* last_error_;
  std::string error_;
  double t_ = 0;
  ContextPtr ctx_;
  VectorPtr y_;
  MatrixPtr a_;
  LinearSolverPtr ls_;
  CvodePtr mem_;
};

// Boost.Odeint's Runge-Kutta-Fehlberg 7(8), one-step, under odeint's controller at the same rtol
// and atol (error per component against atol + rtol (|y| + h |y'|)). A step whose right-hand side
// is not finite is rejected and retried at a quarter of the step, as CVODES treats a recoverable
// failure.
template <int Dim>
class RungeKuttaEngine final : public Engine {
 public:
  RungeKuttaEngine(const std::vector<double>& y0, PlainRhs rhs, void* user_data, const ReferenceOptions& options)
      : rhs_(rhs), data_(user_data), controlled_(odeint::make_controlled(options.atol, options.rtol, Stepper())) {
    std::copy(y0.begin(), y0.end(), y_.begin());
  }
  int size() const override { return Dim; }
  const double* y() const override { return y_.data(); }

  std::string Restart(double t_a, double t_b) override {
    t_ = t_a;
    // The first step's guess; the controller shrinks it within a few rejections if too long.
    if (dt_ == 0.0) dt_ = 1e-3 * (t_b - t_a);
    return "";
  }

  std::string Advance(double tout, long budget, long* segment_steps) override {
    constexpr int kMaxRetries = 30;  // a quarter each: 4^-30 of the step
    int retries = 0;
    while (t_ < tout) {
      if (*segment_steps >= budget) return Message("too much work: the step budget (max_steps) is used up");
      const bool last = t_ + dt_ >= tout;  // lands exactly on tout
      double t = t_, dt = last ? tout - t_ : dt_;
      if (!(t + dt > t)) return Message("step size below the time's resolution");
      finite_ = true;
      std::copy(y_.begin(), y_.end(), saved_.begin());
      const auto result = controlled_.try_step(System{this}, y_, t, dt);
      ++*segment_steps;
      if (!finite_ || !std::all_of(y_.begin(), y_.end(), [](double v) { return std::isfinite(v); })) {
        std::copy(saved_.begin(), saved_.end(), y_.begin());
        if (++retries > kMaxRetries) return Message("right-hand side not finite after repeated step cuts");
        dt_ = 0.25 * (last ? tout - t_ : dt_);
        continue;
      }
      retries = 0;
      if (result == odeint::success) {
        t_ = last ? tout : t;
        dt_ = last ? std::max(dt_, dt) : dt;  // a clipped step keeps the longer suggestion
      } else {
        dt_ = dt;  // the controller's smaller step
      }
    }
    return "";
  }

 private:
  using Vec = std::array<double, Dim>;  // fixed size: no allocation in the steps
  using Stepper = odeint::runge_kutta_fehlberg78<Vec>;
  using Controlled = decltype(odeint::make_controlled(1.0, 1.0, Stepper()));
  struct System {
    RungeKuttaEngine* e;
    void operator()(const Vec& x, Vec& dxdt, double t) const {
      if (e->rhs_(t, x.data(), dxdt.data(), e->data_) != 0) e->finite_ = false;
    }
  };
  std::string Message(const std::string& what) const {
    std::ostringstream os;
    os.precision(17);
    os << "Runge-Kutta-Fehlberg 7(8): " << what << " at t = " << t_ << " s";
    return os.str();
  }
  PlainRhs rhs_;
  void* data_;
  Controlled controlled_;
  Vec y_, saved_;
  double t_ = 0, dt_ = 0;
  bool finite_ = true;
};

// The engine of options.method; null with *error saying why when set-up fails.
std::unique_ptr<Engine> MakeEngine(const std::vector<double>& y0, PlainRhs rhs, void* user_data,
                                   std::string* last_error, const ReferenceOptions& options, std::string* error) {
  if (options.method == ReferenceMethod::kRungeKutta78) {
    switch (y0.size()) {  // the paper's arm open (4) and closed loop (6), chains of 3 to kMaxLinks links
      case 4: return std::make_unique<RungeKuttaEngine<4>>(y0, rhs, user_data, options);
      case 6: return std::make_unique<RungeKuttaEngine<6>>(y0, rhs, user_data, options);
      case 8: return std::make_unique<RungeKuttaEngine<8>>(y0, rhs, user_data, options);
      case 10: return std::make_unique<RungeKuttaEngine<10>>(y0, rhs, user_data, options);
      case 12: return std::make_unique<RungeKuttaEngine<12>>(y0, rhs, user_data, options);
      default:
        *error = "Runge-Kutta-Fehlberg 7(8): no engine for " + std::to_string(y0.size()) + " states";
        return nullptr;
    }
  }
  auto cv = std::make_unique<CvodesEngine>(y0, rhs, user_data, last_error, options);
  if (cv->ready()) return cv;
  *error = cv->error();
  return nullptr;
}

// Integrates segment by segment up to breaks.back() (restarted at every break after the first,
// where a force may jump), landing exactly on every sample time and every break, and calls
// record(t) at each sample time (t = 0 included). begin_segment(t_a) runs before each segment.
// Returns "" or the failure's message.
template <typename BeginSegment, typename Record>
std::string March(Engine& engine, const std::vector<double>& breaks, const std::vector<double>& times,
                  const ReferenceOptions& options, BeginSegment&& begin_segment, Record&& record) {
  const double* yv = engine.y();
  const int n = engine.size();
  std::size_t next = 0;
  if (!times.empty() && times.front() == 0.0) {
    record(0.0);
    next = 1;
  }
  long steps_before_segment = 0;
  double t_a = 0.0;
  for (const double t_b : breaks) {
    if (t_b <= t_a) continue;
    if (std::string e = engine.Restart(t_a, t_b); !e.empty()) return e;
    begin_segment(t_a);

    // Sample times inside (t_a, t_b], then t_b itself to land exactly on the boundary.
    long segment_steps = 0;
    while (true) {
      const long budget = options.max_steps - steps_before_segment;
      const bool sample_here = next < times.size() && times[next] <= t_b;
      const double tout = sample_here ? times[next] : t_b;
      if (std::string e = engine.Advance(tout, budget, &segment_steps); !e.empty()) return e;
      if (!std::all_of(yv, yv + n, [](double v) { return std::isfinite(v); }))
        return "the reference's state is not finite at t = " + std::to_string(tout) + " s";
      if (sample_here) {
        record(tout);
        ++next;
      }
      if (tout >= t_b) break;
    }
    steps_before_segment += segment_steps;
    t_a = t_b;
  }
  if (next != times.size()) return "internal error: not every sample time was reached";
  return "";
}

ReferenceRun Integrate(Problem& pr, const State<double>& x0, double horizon_s, double sample_dt,
                       const ReferenceOptions& options) {
  ReferenceRun run;

  // Input checks that CVODES would otherwise turn into obscure failures.
  if (pr.torque != nullptr) {
    if (!(std::isfinite(pr.tf_s) && pr.tf_s > 0)) {
      run.message = "invalid torque: tf must be finite and positive";
      return run;
    }
  } else if (!(std::isfinite(pr.h->w) && pr.h->w > 0)) {
    run.message = "invalid harmonics: w must be finite and positive";
    return run;
  } else if (pr.h->d < 0 || pr.h->d > kMaxHarmonics) {
    run.message = "invalid harmonics: D out of range";
    return run;
  }
  if (!Finite(x0)) {
    run.message = "invalid initial state: not finite";
    return run;
  }
  if (std::isnan(horizon_s) || std::isinf(horizon_s) || std::isnan(sample_dt) || std::isinf(sample_dt)) {
    run.message = "invalid horizon or sample_dt: not finite";
    return run;
  }
  if (!(options.rtol > 0 && options.atol >= 0 && options.max_steps > 0)) {
    run.message = "invalid reference options: need rtol > 0, atol >= 0, max_steps > 0";
    return run;
  }
  const double tf = pr.torque != nullptr ? pr.tf_s : 2.0 * M_PI / pr.h->w;
  const double t_end = std::max(horizon_s, tf);
  if (sample_dt > 0 && t_end / sample_dt > kMaxSamples) {
    run.message = "sample_dt too small: more than 5e7 samples";
    return run;
  }

  // Segment boundaries: tf, the end, and every disturbance start inside (0, t_end) that is not
  // within kSameTimeS of another boundary.
  std::vector<double> breaks{tf, t_end};
  if (pr.disturbance != nullptr) {
    for (const DisturbanceTerm& term : pr.disturbance->terms) {
      if (term.start_s > kSameTimeS && term.start_s < t_end - kSameTimeS) breaks.push_back(term.start_s);
    }
  }
  if (pr.torque_breaks != nullptr) {
    for (double b : *pr.torque_breaks)
      if (b > kSameTimeS && b < tf - kSameTimeS) breaks.push_back(b);
  }
  // tf and the end first so that a start within kSameTimeS of either is merged into it.
  std::stable_sort(breaks.begin() + 2, breaks.end());
  std::vector<double> merged;
  for (double b : breaks) {
    const bool dup = std::any_of(merged.begin(), merged.end(), [&](double m) { return std::abs(m - b) <= kSameTimeS; });
    if (!dup) merged.push_back(b);
  }
  breaks = merged;
  std::sort(breaks.begin(), breaks.end());

  const std::vector<double> times = SampleTimes(tf, t_end, sample_dt, breaks);
  run.samples.reserve(times.size());

  std::vector<double> y0{x0.q1, x0.q2, x0.dq1, x0.dq2};
  if (pr.observer_on()) {
    // z(0) = -p(q'(0)) so that d_hat(0) = 0.
    const ObserverValues o = Observe(pr.observer_gain, x0, 0.0, 0.0, pr.estimate_d2);
    y0.push_back(-o.p1);
    y0.push_back(-o.p2);
  }
  const std::unique_ptr<Engine> engine = MakeEngine(y0, Rhs, &pr, &pr.last_error, options, &run.message);
  if (!engine) return run;
  const double* yv = engine->y();

  // Records the sample at time t from the current solution vector (right-continuous forces).
  auto record = [&](double t) {
    const State<double> x{yv[0], yv[1], yv[2], yv[3]};
    const double z1 = pr.observer_on() ? yv[4] : 0.0;
    const double z2 = pr.observer_on() ? yv[5] : 0.0;
    const Forces f = EvalForces(pr, t, x, z1, z2, t < tf, t);  // right-continuous at jumps
    Sample s;
    s.t = t;
    s.q = {x.q1, x.q2};
    s.dq = {x.dq1, x.dq2};
    s.tau = {f.tau1, 0.0};
    s.d1 = f.d1;
    s.d_hat1 = pr.observer_on() ? f.obs.d_hat1 : 0.0;
    s.d_hat2 = pr.observer_on() ? f.obs.d_hat2 : 0.0;
    run.max_abs_dq2 = std::max(run.max_abs_dq2, std::abs(x.dq2));
    if (t == tf) run.at_tf = x;
    if (t == t_end) run.at_end = x;
    run.samples.push_back(std::move(s));
  };

  run.message = March(
      *engine, breaks, times, options,
      [&](double t_a) {
        pr.torque_on = t_a < tf;
        pr.segment_start_s = t_a;
      },
      record);
  run.ok = run.message.empty();
  return run;
}

}  // namespace

const char* ToString(ReferenceMethod m) {
  switch (m) {
    case ReferenceMethod::kBdf: return "bdf";
    case ReferenceMethod::kAdams: return "adams";
    case ReferenceMethod::kRungeKutta78: return "rk78";
  }
  return "unknown";
}

VerificationSettings VerificationPair(const ReferenceOptions& base) {
  VerificationSettings v{base, base};
  v.reported.method = ReferenceMethod::kAdams;
  v.check.method = ReferenceMethod::kRungeKutta78;
  return v;
}

ReferenceRun SimulateReference(const PendubotModel& model, const Harmonics<double>& h, const State<double>& x0,
                               double horizon_s, double sample_dt, const ReferenceOptions& options) {
  Problem pr;
  pr.model = &model;
  pr.h = &h;
  return Integrate(pr, x0, horizon_s, sample_dt, options);
}

ReferenceRun SimulateReferenceTorque(const PendubotModel& model, const std::function<double(double)>& torque,
                                     double tf_s, const std::vector<double>& breaks, const State<double>& x0,
                                     double horizon_s, double sample_dt, const ReferenceOptions& options) {
  Problem pr;
  pr.model = &model;
  pr.torque = &torque;
  pr.tf_s = tf_s;
  pr.torque_breaks = &breaks;
  return Integrate(pr, x0, horizon_s, sample_dt, options);
}

ReferenceRun SimulateClosedLoop(const PendubotModel& model, const Harmonics<double>& h, const State<double>& x0,
                                const Disturbance& d, double observer_gain, double horizon_s, double sample_dt,
                                const ReferenceOptions& options, const PendubotModel* plant, bool estimate_d2) {
  Problem pr;
  pr.model = &model;
  pr.plant = plant;
  pr.estimate_d2 = estimate_d2;
  pr.h = &h;
  pr.disturbance = d.empty() ? nullptr : &d;
  // A NaN gain would fail "> 0" and quietly switch the observer off: report it instead.
  if (!std::isfinite(observer_gain)) {
    ReferenceRun run;
    run.message = "invalid observer gain: not finite";
    return run;
  }
  pr.observer_gain = observer_gain > 0 ? observer_gain : 0.0;
  return Integrate(pr, x0, horizon_s, sample_dt, options);
}

double ObserverGainByRule(const PendubotModel& model, const Harmonics<double>& h, const State<double>& x0,
                          double horizon_s, double margin, const ReferenceOptions& options) {
  // c > a3 max|q2'| (the convergence condition under eq. 22), on a 1 ms grid of the nominal run.
  const ReferenceRun nominal = SimulateReference(model, h, x0, horizon_s, 1e-3, options);
  if (!nominal.ok) throw std::runtime_error("ObserverGainByRule: nominal run failed: " + nominal.message);
  return margin * model.params().a3 * nominal.max_abs_dq2;
}

namespace {

// The chain's right-hand side under torque functions, for one n chosen once per run.
struct ChainTorqueRhsData {
  const void* model = nullptr;  // ChainModel<N>
  std::span<const std::function<double(double)>> torques;
  int active[kMaxLinks] = {};  // 0-based joint of each torque
  bool torque_on = true;
  const Disturbance* disturbance = nullptr;  // added at disturbed_joint at every time (null: none)
  int disturbed_joint = 0;                   // 0-based
  double segment_start_s = 0;                // the current segment's left end (a step there is on)
  std::string last_error;
};

double ChainDisturbance(const ChainTorqueRhsData& pr, double t) {
  return pr.disturbance != nullptr ? pr.disturbance->At(t, pr.segment_start_s + kSameTimeS) : 0.0;
}

template <int N>
std::array<double, N> ChainFunctionTorques(const ChainTorqueRhsData& pr, double t, bool on) {
  std::array<double, N> tau{};
  if (!on) return tau;
  for (size_t s = 0; s < pr.torques.size(); ++s) tau[pr.active[s]] = pr.torques[s](t);
  return tau;
}

template <int N>
int ChainTorqueRhs(double t, const double* yv, double* dv, void* user_data) {
  const ChainTorqueRhsData& pr = *static_cast<const ChainTorqueRhsData*>(user_data);
  const auto& model = *static_cast<const ChainModel<N>*>(pr.model);
  ChainState<double, N> x;
  for (int j = 0; j < N; ++j) {
    x.q[j] = yv[j];
    x.dq[j] = yv[N + j];
  }
  auto tau = ChainFunctionTorques<N>(pr, t, pr.torque_on);
  if (pr.disturbance != nullptr) tau[pr.disturbed_joint] += ChainDisturbance(pr, t);
  const auto ddq = model.Accelerations(x, tau);
  bool finite = true;
  for (int j = 0; j < N; ++j) {
    dv[j] = x.dq[j];
    dv[N + j] = ddq[j];
    finite = finite && std::isfinite(ddq[j]);
  }
  return finite ? 0 : 1;
}

template <int N>
ChainReferenceRun IntegrateChainTorque(const ChainParams& chain, std::span<const std::function<double(double)>> torques,
                                       double tf_s, const std::vector<double>& torque_breaks,
                                       std::span<const double> x0, double horizon_s, double sample_dt,
                                       const ReferenceOptions& options, const Disturbance* disturbance = nullptr,
                                       int disturbed_joint = 1) {
  ChainReferenceRun run;
  const ChainModel<N> model(chain);
  ChainTorqueRhsData pr;
  pr.model = &model;
  pr.torques = torques;
  if (disturbance != nullptr && !disturbance->empty()) {
    if (disturbed_joint < 1 || disturbed_joint > N) {
      run.message = "invalid disturbance: joint " + std::to_string(disturbed_joint) + " of " + std::to_string(N);
      return run;
    }
    pr.disturbance = disturbance;
    pr.disturbed_joint = disturbed_joint - 1;
  }
  const std::vector<int> active = chain.active();
  if (torques.size() != active.size()) {
    run.message = "invalid torques: " + std::to_string(torques.size()) + " functions for " +
                  std::to_string(active.size()) + " active joints";
    return run;
  }
  for (size_t s = 0; s < active.size(); ++s) {
    if (!torques[s]) {
      run.message = "invalid torques: an empty function";
      return run;
    }
    pr.active[s] = active[s] - 1;
  }
  if (!(std::isfinite(tf_s) && tf_s > 0)) {
    run.message = "invalid torque: tf must be finite and positive";
    return run;
  }
  if (x0.size() != 2 * N || !std::all_of(x0.begin(), x0.end(), [](double v) { return std::isfinite(v); })) {
    run.message = "invalid initial state: wrong size or not finite";
    return run;
  }
  if (!std::isfinite(horizon_s) || !std::isfinite(sample_dt)) {
    run.message = "invalid horizon or sample_dt: not finite";
    return run;
  }
  if (!(options.rtol > 0 && options.atol >= 0 && options.max_steps > 0)) {
    run.message = "invalid reference options: need rtol > 0, atol >= 0, max_steps > 0";
    return run;
  }
  const double tf = tf_s, t_end = std::max(horizon_s, tf);
  if (sample_dt > 0 && t_end / sample_dt > kMaxSamples) {
    run.message = "sample_dt too small: more than 5e7 samples";
    return run;
  }
  // tf, the end, then the torque's breaks strictly inside (0, tf), merged within kSameTimeS (tf
  // and the end win).
  std::vector<double> breaks{tf, t_end};
  for (double b : torque_breaks)
    if (b > kSameTimeS && b < tf - kSameTimeS) breaks.push_back(b);
  if (pr.disturbance != nullptr)
    for (const DisturbanceTerm& term : pr.disturbance->terms)
      if (term.start_s > kSameTimeS && term.start_s < t_end - kSameTimeS) breaks.push_back(term.start_s);
  std::vector<double> merged;
  for (double b : breaks)
    if (std::none_of(merged.begin(), merged.end(), [&](double m) { return std::abs(m - b) <= kSameTimeS; }))
      merged.push_back(b);
  breaks = std::move(merged);
  std::sort(breaks.begin(), breaks.end());
  const std::vector<double> times = SampleTimes(tf, t_end, sample_dt, breaks);

  const std::unique_ptr<Engine> engine = MakeEngine(std::vector<double>(x0.begin(), x0.end()), ChainTorqueRhs<N>, &pr,
                                                    &pr.last_error, options, &run.message);
  if (!engine) return run;
  const double* yv = engine->y();

  auto record = [&](double t) {
    if (t == tf) run.at_tf.assign(yv, yv + 2 * N);
    if (t == t_end) run.at_end.assign(yv, yv + 2 * N);
    if (!(sample_dt > 0)) return;
    Sample s;
    s.t = t;
    s.q.assign(yv, yv + N);
    s.dq.assign(yv + N, yv + 2 * N);
    const auto tau = ChainFunctionTorques<N>(pr, t, t < tf);  // right-continuous at tf
    s.tau.assign(tau.begin(), tau.end());
    s.d1 = ChainDisturbance(pr, t);
    run.samples.push_back(std::move(s));
  };
  run.message = March(
      *engine, breaks, times, options,
      [&](double t_a) {
        pr.torque_on = t_a < tf;
        pr.segment_start_s = t_a;
      },
      record);
  run.ok = run.message.empty() && run.at_tf.size() == 2 * N;
  if (run.message.empty() && !run.ok) run.message = "internal error: not every sample time was reached";
  return run;
}

}  // namespace

ChainReferenceRun SimulateChainReferenceTorque(const ChainParams& chain,
                                               std::span<const std::function<double(double)>> torques, double tf_s,
                                               const std::vector<double>& breaks, std::span<const double> x0,
                                               double horizon_s, double sample_dt, const ReferenceOptions& options) {
  switch (chain.links) {
    case 2: return IntegrateChainTorque<2>(chain, torques, tf_s, breaks, x0, horizon_s, sample_dt, options);
    case 3: return IntegrateChainTorque<3>(chain, torques, tf_s, breaks, x0, horizon_s, sample_dt, options);
    case 4: return IntegrateChainTorque<4>(chain, torques, tf_s, breaks, x0, horizon_s, sample_dt, options);
    case 5: return IntegrateChainTorque<5>(chain, torques, tf_s, breaks, x0, horizon_s, sample_dt, options);
    case 6: return IntegrateChainTorque<6>(chain, torques, tf_s, breaks, x0, horizon_s, sample_dt, options);
    default: {
      ChainReferenceRun run;
      run.message = "chain must have 2 to " + std::to_string(kMaxLinks) + " links";
      return run;
    }
  }
}

namespace {

// The Fourier series as one torque function per active joint, cut at tf = 2 pi / w (the torque-
// function integrator's own cut); empty with *tf = 0 for a w that is not finite and positive.
std::vector<std::function<double(double)>> FourierTorques(const JointHarmonics<double>& h, double* tf) {
  const double w = h.joints > 0 ? h.joint[0].w : 0.0;
  *tf = std::isfinite(w) && w > 0 ? 2.0 * M_PI / w : 0.0;
  std::vector<std::function<double(double)>> torques;
  if (*tf > 0)
    for (int s = 0; s < h.joints; ++s) torques.push_back([&h, s](double t) { return HarmonicSum(h.joint[s], t); });
  return torques;
}

ChainReferenceRun InvalidHarmonics() {
  ChainReferenceRun run;
  run.message = "invalid harmonics: w must be finite and positive";
  return run;
}

}  // namespace

// The Fourier series as torque functions (zero from tf = 2 pi / w on) plus the disturbance at one joint.
ChainReferenceRun SimulateChainClosedLoop(const ChainParams& plant, const JointHarmonics<double>& h,
                                          std::span<const double> x0, const Disturbance& d, int joint, double horizon_s,
                                          double sample_dt, const ReferenceOptions& options) {
  double tf = 0;
  const std::vector<std::function<double(double)>> torques = FourierTorques(h, &tf);
  if (tf == 0) return InvalidHarmonics();
  switch (plant.links) {
    case 2: return IntegrateChainTorque<2>(plant, torques, tf, {}, x0, horizon_s, sample_dt, options, &d, joint);
    case 3: return IntegrateChainTorque<3>(plant, torques, tf, {}, x0, horizon_s, sample_dt, options, &d, joint);
    case 4: return IntegrateChainTorque<4>(plant, torques, tf, {}, x0, horizon_s, sample_dt, options, &d, joint);
    case 5: return IntegrateChainTorque<5>(plant, torques, tf, {}, x0, horizon_s, sample_dt, options, &d, joint);
    case 6: return IntegrateChainTorque<6>(plant, torques, tf, {}, x0, horizon_s, sample_dt, options, &d, joint);
    default: {
      ChainReferenceRun run;
      run.message = "chain must have 2 to " + std::to_string(kMaxLinks) + " links";
      return run;
    }
  }
}

// The Fourier series are torque functions like any other: one HarmonicSum per active joint, cut at
// tf = 2 pi / w (the torque-function integrator's own cut), no breaks inside.
ChainReferenceRun SimulateChainReference(const ChainParams& chain, const JointHarmonics<double>& h,
                                         std::span<const double> x0, double horizon_s, double sample_dt,
                                         const ReferenceOptions& options) {
  double tf = 0;
  const std::vector<std::function<double(double)>> torques = FourierTorques(h, &tf);
  if (tf == 0) return InvalidHarmonics();
  return SimulateChainReferenceTorque(chain, torques, tf, {}, x0, horizon_s, sample_dt, options);
}

}  // namespace pendubench
