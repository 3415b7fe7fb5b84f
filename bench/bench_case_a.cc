// Google Benchmark suite for the hot paths on Case A: fitness, Jacobian, reference verification,
// one PSO generation through Objective::EvaluateBatch, one Ceres LM solve, and the scaling studies
// (harmonics D, step count with the accuracy it buys, reference horizon, threads).
//
// Every benchmark reports its accuracy as counters:
//   terminal_err     max |x(tf) - x_ref(tf)| over (q1, q2, q1', q2'), x_ref by CVODES at rtol 1e-13
//   allocs_per_iter  heap allocations per iteration (a counting operator new below)
//
// Run: build/bench/bench_case_a --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//        --benchmark_out=results/performance/bench.json --benchmark_out_format=json
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <new>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/batch.h"
#include "core/case.h"
#include "core/objective.h"
#include "core/parallel.h"
#include "core/problem.h"
#include "core/reference.h"
#include "core/rollout.h"

// ---- counting allocator: every heap allocation in the process passes here ----
namespace {
std::atomic<long> g_allocs{0};
}
// GCC pairs the inlined malloc/free of replaced operators with new/delete and warns falsely.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t al) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, (n + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace pendubench {
namespace {

const std::vector<double> kPaperThetaA{4.57, 3.81, 4.65, 3.84, 0.0, 4.16, 2.41, 5.71};

// A committed case at the base fidelity (80 steps, the cost unit): the benchmarks time one rollout
// of the same work on every case, whatever fidelity the project would choose for it (core/fidelity.h).
Case NamedCase(const std::string& name) {
  Case c = LoadCase(std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/" + name + ".toml");
  if (c.integrator.steps == 0) c.integrator.steps = IntegratorSettings::kBaseSteps;
  return c;
}

using X2 = ChainState<double, 2>;

std::vector<double> Flat(const X2& x) { return {x.q[0], x.q[1], x.dq[0], x.dq[1]}; }

double MaxDiff(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return INFINITY;
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

X2 StartOf(const Case& c) { return {{c.start_q[0], c.start_q[1]}, {c.start_dq[0], c.start_dq[1]}}; }

struct NoVisit {
  template <typename... A>
  void operator()(const A&...) const {}
};

// The tight reference: CVODES one decade tighter than verification.
ReferenceOptions TightReference() {
  ReferenceOptions o;
  o.rtol = 1e-13;
  o.atol = 1e-15;
  return o;
}

// x(tf) = (q, q') by the tight reference, every joint.
std::vector<double> ReferenceTerminal(const SteeringProblem& p, std::span<const double> theta) {
  const TerminalReport r = p.Verify(theta, TightReference());
  std::vector<double> x(r.q);
  x.insert(x.end(), r.dq.begin(), r.dq.end());
  return x;
}

// The fast integrator's terminal error against the tight reference, over every joint's angle and rate.
double FastError(const SteeringProblem& p, std::span<const double> theta) {
  std::vector<double> x(p.state_size());
  if (!p.Terminal(theta, x)) return INFINITY;
  return MaxDiff(x, ReferenceTerminal(p, theta));
}

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void SetAllocs(benchmark::State& state, long before) {
  state.counters["allocs_per_iter"] =
      static_cast<double>(g_allocs.load() - before) / std::max<int64_t>(1, state.iterations());
}

const SteeringProblem& ProblemA() {
  static const SteeringProblem p(NamedCase("case_a"));
  return p;
}

// Points of one swarm: uniform in the case bounds from raw mt19937_64 bits (fixed seed).
std::vector<std::vector<double>> Swarm(const SteeringProblem& p, int size, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Bounds b = p.bounds();
  std::vector<std::vector<double>> pts(size, std::vector<double>(b.lower.size()));
  for (auto& x : pts)
    for (size_t j = 0; j < x.size(); ++j)
      x[j] = b.lower[j] + (b.upper[j] - b.lower[j]) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
  return pts;
}

// ---- the headline benchmarks ----

void BM_FitnessCaseA(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  std::vector<double> theta = kPaperThetaA;
  const long before = g_allocs.load();
  for (auto _ : state) {
    benchmark::DoNotOptimize(theta.data());
    benchmark::DoNotOptimize(p.Fitness(theta));
  }
  SetAllocs(state, before);
  state.counters["terminal_err"] = FastError(p, theta);
  state.counters["steps"] = p.steps();
  state.counters["ft"] = p.Fitness(theta);
}
BENCHMARK(BM_FitnessCaseA);

void BM_JacobianCaseA(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  std::vector<double> theta = kPaperThetaA;
  double r[4], jac[4 * 8];
  const long before = g_allocs.load();
  for (auto _ : state) {
    benchmark::DoNotOptimize(theta.data());
    benchmark::DoNotOptimize(p.Jacobian(theta, r, jac));
    benchmark::ClobberMemory();
  }
  SetAllocs(state, before);
  state.counters["terminal_err"] = FastError(p, theta);
  state.counters["parameters"] = p.num_parameters();
}
BENCHMARK(BM_JacobianCaseA);

// One multiple-shooting segment (10 of the 80 steps) with d end / d(theta, start): the Jacobian
// ipopt.multiple_shooting asks for per segment.
void BM_SegmentJacobianCaseA(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  std::vector<double> theta = kPaperThetaA;
  const std::vector<double> start{0.1, -0.2, 0.5, -0.3};
  std::vector<double> end(4);
  std::vector<double> jac(4 * (theta.size() + 4));
  const ShootingSegments& segments = *p.segments();
  const long before = g_allocs.load();
  for (auto _ : state) {
    benchmark::DoNotOptimize(theta.data());
    benchmark::DoNotOptimize(segments.Segment(theta, start, 30, 40, end, jac));
    benchmark::ClobberMemory();
  }
  SetAllocs(state, before);
  state.counters["directions"] = static_cast<double>(theta.size() + 4);
}
BENCHMARK(BM_SegmentJacobianCaseA);

// ---- n-link chains: the three-link passive-middle case (16 free parameters) ----

const SteeringProblem& ProblemThreeLink() {
  static const SteeringProblem p(NamedCase("three_link_passive_middle"));
  return p;
}

std::vector<double> ThreeLinkTheta() {
  std::vector<double> theta(ProblemThreeLink().num_parameters());
  theta[0] = 4.5;
  for (size_t j = 1; j < theta.size(); ++j) theta[j] = 1.2 * std::sin(1.3 * double(j)) + 0.4;
  return theta;
}

void BM_FitnessThreeLink(benchmark::State& state) {
  const SteeringProblem& p = ProblemThreeLink();
  std::vector<double> theta = ThreeLinkTheta();
  const long before = g_allocs.load();
  for (auto _ : state) {
    benchmark::DoNotOptimize(theta.data());
    benchmark::DoNotOptimize(p.Fitness(theta));
  }
  SetAllocs(state, before);
  state.counters["terminal_err"] = FastError(ProblemThreeLink(), theta);
  state.counters["parameters"] = p.num_parameters();
}
BENCHMARK(BM_FitnessThreeLink);

void BM_JacobianThreeLink(benchmark::State& state) {
  const SteeringProblem& p = ProblemThreeLink();
  std::vector<double> theta = ThreeLinkTheta();
  std::vector<double> r(p.num_residuals()), jac(p.num_residuals() * theta.size());
  const long before = g_allocs.load();
  for (auto _ : state) {
    benchmark::DoNotOptimize(theta.data());
    benchmark::DoNotOptimize(p.Jacobian(theta, r, jac));
    benchmark::ClobberMemory();
  }
  SetAllocs(state, before);
  state.counters["parameters"] = p.num_parameters();
}
BENCHMARK(BM_JacobianThreeLink);

void BM_VerifyCaseA(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  TerminalReport rep;
  for (auto _ : state) benchmark::DoNotOptimize(rep = p.Verify(kPaperThetaA));
  // Verification (the pair: CVODES Adams-Moulton and Runge-Kutta-Fehlberg 7(8) at rtol 1e-12); the
  // reported terminal state against the tighter reference (BDF at rtol 1e-13), and the two
  // figures' disagreement.
  std::vector<double> x(rep.q);
  x.insert(x.end(), rep.dq.begin(), rep.dq.end());
  state.counters["terminal_err"] = MaxDiff(x, ReferenceTerminal(p, kPaperThetaA));
  state.counters["ft_rel_diff"] = std::abs(rep.ft - rep.ft_check) / rep.ft;
}
BENCHMARK(BM_VerifyCaseA)->Unit(benchmark::kMicrosecond);

// One reference method at the case's tolerances (0 BDF, 1 Adams-Moulton, 2 Runge-Kutta-Fehlberg
// 7(8)), with its terminal error against BDF at rtol 1e-13: what each figure of the pair costs, and
// what BDF (the reference before the pair) would.
void BM_VerifyCaseAMethod(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  ReferenceOptions o = p.reference_options();
  o.method = static_cast<ReferenceMethod>(state.range(0));
  state.SetLabel(ToString(o.method));
  TerminalReport rep;
  for (auto _ : state) benchmark::DoNotOptimize(rep = p.Verify(kPaperThetaA, o));
  std::vector<double> x(rep.q);
  x.insert(x.end(), rep.dq.begin(), rep.dq.end());
  state.counters["terminal_err"] = MaxDiff(x, ReferenceTerminal(p, kPaperThetaA));
}
BENCHMARK(BM_VerifyCaseAMethod)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// One swarm evaluation of 40 particles through the Objective, on 1 or 2 threads.
// Point by point (ScalarOnly below), as before the SIMD batches.
const Problem& ScalarProblemA();
void BM_PsoGenerationCaseA(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  const int threads = static_cast<int>(state.range(0));
  const auto swarm = Swarm(p, 40, 2019);
  ThreadPool pool(threads);
  Objective objective(ScalarProblemA(), Budget{}, threads > 1 ? &pool : nullptr);
  std::vector<double> ft(swarm.size());
  const long before = g_allocs.load();
  const double cpu0 = ProcessCpuSeconds();
  for (auto _ : state) {
    objective.EvaluateBatch(swarm, ft);
    benchmark::ClobberMemory();
  }
  // CPU seconds of all threads per particle: equal on 1 and 2 threads when the pool adds no
  // overhead, whatever the machine's load does to the wall time.
  state.counters["process_cpu_us_per_item"] =
      (ProcessCpuSeconds() - cpu0) * 1e6 /
      (static_cast<double>(state.iterations()) * static_cast<double>(swarm.size()));
  SetAllocs(state, before);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(swarm.size()));
  std::vector<double> errs;
  for (const auto& x : swarm) errs.push_back(FastError(p, x));
  std::sort(errs.begin(), errs.end());
  state.counters["terminal_err"] = errs[errs.size() / 2];  // median over the swarm
  state.counters["terminal_err_max"] = errs.back();
  state.counters["threads"] = threads;
}
BENCHMARK(BM_PsoGenerationCaseA)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

// ---- SIMD batches (core/batch.h): points per second as items processed ----

// Path 0 scalar, 1 AVX2, 2 AVX-512; skipped where the CPU lacks it.
bool SelectPath(benchmark::State& state, int arg, SimdPath* path) {
  *path = arg == 0 ? SimdPath::kScalar : arg == 1 ? SimdPath::kAvx2 : SimdPath::kAvx512;
  state.SetLabel(ToString(*path));
  if (SimdPathSupported(*path)) return true;
  state.SkipWithError("path not supported on this CPU");
  return false;
}

// The fitness of a swarm (range(1) points) through SteeringProblem::FitnessBatch on path range(0),
// one thread. Per-point cost is 1 / items_per_second, to set against the scalar fitness benchmark.
// Accuracy: each lane against the scalar fitness (the same numbers). The swarm's points, for more
// counters.
std::vector<std::vector<double>> FitnessBatch(benchmark::State& state, const SteeringProblem& p) {
  SimdPath path;
  if (!SelectPath(state, static_cast<int>(state.range(0)), &path)) return {};
  const auto swarm = Swarm(p, static_cast<int>(state.range(1)), 2019);
  std::vector<double> ft(swarm.size());
  const long before = g_allocs.load();
  for (auto _ : state) {
    p.FitnessBatch(swarm, ft, path);
    benchmark::ClobberMemory();
  }
  SetAllocs(state, before);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(swarm.size()));
  double worst_rel = 0;
  for (size_t i = 0; i < swarm.size(); ++i)
    worst_rel = std::max(worst_rel, std::abs(ft[i] - p.Fitness(swarm[i])) / std::abs(p.Fitness(swarm[i])));
  state.counters["max_rel_diff_vs_scalar"] = worst_rel;
  state.counters["lanes"] = SimdLanes(path);
  return swarm;
}

// Case A, against BM_FitnessCaseA; also the swarm's median error against the tight reference.
void BM_FitnessBatchCaseA(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  const auto swarm = FitnessBatch(state, p);
  if (swarm.empty()) return;
  std::vector<double> errs;
  for (const auto& x : swarm) errs.push_back(FastError(p, x));
  std::sort(errs.begin(), errs.end());
  state.counters["terminal_err"] = errs[errs.size() / 2];
}
BENCHMARK(BM_FitnessBatchCaseA)->Args({0, 40})->Args({1, 40})->Args({2, 40})->Args({2, 8});

// The three-link chain (joint 2 passive), against BM_FitnessThreeLink.
void BM_FitnessBatchThreeLink(benchmark::State& state) { FitnessBatch(state, ProblemThreeLink()); }
BENCHMARK(BM_FitnessBatchThreeLink)->Args({0, 40})->Args({1, 40})->Args({2, 40});

// The Pendubot without its batch capability: Objective::EvaluateBatch then evaluates point by
// point, as before the SIMD path existed (the baseline of BM_PsoGenerationBatchCaseA).
class ScalarOnly final : public Problem {
 public:
  explicit ScalarOnly(const Problem& p) : p_(p) {}
  int num_parameters() const override { return p_.num_parameters(); }
  Bounds bounds() const override { return p_.bounds(); }
  int num_residuals() const override { return p_.num_residuals(); }
  int num_constraints() const override { return p_.num_constraints(); }
  double eps0() const override { return p_.eps0(); }
  double Fitness(std::span<const double> t) const override { return p_.Fitness(t); }
  bool Residuals(std::span<const double> t, std::span<double> r) const override { return p_.Residuals(t, r); }
  bool Jacobian(std::span<const double> t, std::span<double> r, std::span<double> j) const override {
    return p_.Jacobian(t, r, j);
  }
  bool Constraints(std::span<const double> t, std::span<double> c, double* f) const override {
    return p_.Constraints(t, c, f);
  }
  bool ConstraintJacobian(std::span<const double> t, std::span<double> c, std::span<double> j,
                          double* f) const override {
    return p_.ConstraintJacobian(t, c, j, f);
  }
  TerminalReport Verify(std::span<const double> t) const override { return p_.Verify(t); }
  TerminalReport Evaluate(std::span<const double> t) const override { return p_.Evaluate(t); }

 private:
  const Problem& p_;
};

// One swarm evaluation of 40 particles through the Objective with the batch capability (the widest
// path this CPU runs), on 1 or 2 threads: set against BM_PsoGenerationCaseA.
void BM_PsoGenerationBatchCaseA(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  const int threads = static_cast<int>(state.range(0));
  const auto swarm = Swarm(p, 40, 2019);
  ThreadPool pool(threads);
  Objective objective(p, Budget{}, threads > 1 ? &pool : nullptr);
  std::vector<double> ft(swarm.size());
  const long before = g_allocs.load();
  for (auto _ : state) {
    objective.EvaluateBatch(swarm, ft);
    benchmark::ClobberMemory();
  }
  SetAllocs(state, before);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(swarm.size()));
  state.SetLabel(ToString(BestSimdPath()));
  state.counters["threads"] = threads;
  state.counters["lanes"] = p.batch_lanes();
}
const Problem& ScalarProblemA() {
  static const ScalarOnly p(ProblemA());
  return p;
}
BENCHMARK(BM_PsoGenerationBatchCaseA)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

// The residual r (|r|^2 = ft) with SteeringProblem::Jacobian, for Ceres.
// Stops the solve once ft = |r|^2 = 2 cost reaches the case's eps0 (the paper's success threshold).
class StopAtFitness final : public ceres::IterationCallback {
 public:
  explicit StopAtFitness(double ft) : ft_(ft) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    return 2 * s.cost <= ft_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  double ft_;
};

class ResidualCost final : public ceres::SizedCostFunction<4, 8> {
 public:
  explicit ResidualCost(const SteeringProblem& p) : p_(p) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::span<const double> theta(parameters[0], 8);
    if (jacobians != nullptr && jacobians[0] != nullptr)
      return p_.Jacobian(theta, std::span<double>(residuals, 4), std::span<double>(jacobians[0], 32));
    return p_.Residuals(theta, std::span<double>(residuals, 4));
  }

 private:
  const SteeringProblem& p_;
};

void BM_CeresSolveCaseA(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  std::vector<double> theta;
  ceres::Solver::Summary summary;
  StopAtFitness stop(p.eps0());
  for (auto _ : state) {
    theta = kPaperThetaA;
    ceres::Problem problem;
    problem.AddResidualBlock(new ResidualCost(p), nullptr, theta.data());
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 100;
    options.function_tolerance = 1e-20;
    options.gradient_tolerance = 1e-20;
    options.parameter_tolerance = 1e-14;
    options.logging_type = ceres::SILENT;
    options.callbacks.push_back(&stop);
    ceres::Solve(options, &problem, &summary);
  }
  state.counters["terminal_err"] = FastError(p, theta);
  state.counters["final_ft"] = p.Fitness(theta);
  state.counters["verified_ft"] = p.Verify(theta).ft;
  state.counters["iterations"] = static_cast<double>(summary.iterations.size());
  state.counters["jacobians"] = summary.num_jacobian_evaluations;
  state.counters["target_ft"] = p.eps0();
}
BENCHMARK(BM_CeresSolveCaseA)->Unit(benchmark::kMillisecond);

// ---- scaling ----

// Cost against the number of harmonics D (1..12), paper layout, default scheme and steps. theta:
// the printed Case A solution for the first four harmonics, small amplitudes above.
std::vector<double> ThetaForD(int d) {
  const double a[4] = {3.81, 4.65, 3.84, 0.0}, phi[4] = {0.0, 4.16, 2.41, 5.71};
  std::vector<double> t{4.57};
  for (int i = 0; i < d; ++i) t.push_back(i < 4 ? a[i] : 0.1);
  for (int i = 1; i < d; ++i) t.push_back(i < 4 ? phi[i] : 1.0);
  return t;
}

const SteeringProblem& ProblemD(int d) {
  static std::vector<std::unique_ptr<SteeringProblem>> cache(kMaxHarmonics + 1);
  if (!cache[d]) {
    Case c = NamedCase("case_a");
    c.layout = ControllerLayout::Paper(d);
    cache[d] = std::make_unique<SteeringProblem>(c);
  }
  return *cache[d];
}

void BM_FitnessVsHarmonics(benchmark::State& state) {
  const int d = static_cast<int>(state.range(0));
  const SteeringProblem& p = ProblemD(d);
  const std::vector<double> theta = ThetaForD(d);
  for (auto _ : state) benchmark::DoNotOptimize(p.Fitness(theta));
  state.counters["terminal_err"] = FastError(p, theta);
  state.counters["D"] = d;
}
BENCHMARK(BM_FitnessVsHarmonics)->DenseRange(1, 12);

void BM_JacobianVsHarmonics(benchmark::State& state) {
  const int d = static_cast<int>(state.range(0));
  const SteeringProblem& p = ProblemD(d);
  const std::vector<double> theta = ThetaForD(d);
  std::vector<double> r(4), jac(4 * theta.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.Jacobian(theta, r, jac));
    benchmark::ClobberMemory();
  }
  state.counters["terminal_err"] = FastError(p, theta);
  state.counters["D"] = d;
  state.counters["parameters"] = p.num_parameters();
}
BENCHMARK(BM_JacobianVsHarmonics)->DenseRange(1, 12);

// Cost and accuracy against the step count, for each scheme: ft from x(tf) as in Fitness.
template <typename Scheme>
void BM_FitnessVsSteps(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  const int n = static_cast<int>(state.range(0));
  const TimeGrid grid(Scheme{}, n, 4);
  const Case& c = p.problem_case();
  const ChainModel<2> model(c.model);
  JointHarmonics<double> h = c.layout.ExpandJoints(kPaperThetaA.data());
  const X2 x0 = StartOf(c);
  auto fitness = [&] {
    const X2 x = ChainRolloutSteps<Scheme>(model, grid, h, x0, 0, n, NoVisit{});
    const double e1 = x.q[0] - c.target_q[0], e2 = x.q[1] - c.target_q[1];
    return model.KineticEnergy(x) + c.beta[0] * e1 * e1 + c.beta[1] * e2 * e2;
  };
  for (auto _ : state) {
    benchmark::DoNotOptimize(h);  // the whole struct ("+m"): the register form corrupts a double here
    benchmark::DoNotOptimize(fitness());
  }
  const X2 x = ChainRolloutSteps<Scheme>(model, grid, h, x0, 0, n, NoVisit{});
  state.counters["terminal_err"] = MaxDiff(Flat(x), ReferenceTerminal(p, kPaperThetaA));
  state.counters["steps"] = n;
  state.counters["stages"] = n * Scheme::kStages;
}
BENCHMARK_TEMPLATE(BM_FitnessVsSteps, Rk4Scheme)->Arg(100)->Arg(200)->Arg(350)->Arg(700)->Arg(1400)->Arg(2800);
BENCHMARK_TEMPLATE(BM_FitnessVsSteps, Rk6Scheme)->Arg(60)->Arg(80)->Arg(120)->Arg(160)->Arg(200)->Arg(300);
BENCHMARK_TEMPLATE(BM_FitnessVsSteps, Dop853Scheme)
    ->Arg(20)
    ->Arg(30)
    ->Arg(40)
    ->Arg(50)
    ->Arg(60)
    ->Arg(80)
    ->Arg(120)
    ->Arg(160);

// Accuracy across the box: fitness over 60 uniform points of the bounds (a mixed, realistic
// workload), with the median, 90th percentile and worst terminal error over those points.
// range(0): 0 = Case A, 1 = Case B; range(1): steps.
const std::vector<std::pair<JointHarmonics<double>, std::vector<double>>>& BoxPoints(int which) {
  static std::vector<std::pair<JointHarmonics<double>, std::vector<double>>> cache[2];
  auto& pts = cache[which];
  if (pts.empty()) {
    static const SteeringProblem b(NamedCase("case_b"));
    const SteeringProblem& p = which == 0 ? ProblemA() : b;
    for (const auto& theta : Swarm(p, 60, 11))
      pts.emplace_back(p.layout().ExpandJoints(theta.data()), ReferenceTerminal(p, theta));
  }
  return pts;
}

template <typename Scheme>
void BM_BoxAccuracy(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0)), n = static_cast<int>(state.range(1));
  static const SteeringProblem b(NamedCase("case_b"));
  const SteeringProblem& p = which == 0 ? ProblemA() : b;
  const auto& pts = BoxPoints(which);
  const TimeGrid grid(Scheme{}, n, 4);
  const ChainModel<2> model(p.problem_case().model);
  const X2 x0 = StartOf(p.problem_case());
  auto rollout = [&](const JointHarmonics<double>& h) {
    return ChainRolloutSteps<Scheme>(model, grid, h, x0, 0, n, NoVisit{});
  };
  for (auto _ : state)
    for (const auto& pt : pts) benchmark::DoNotOptimize(rollout(pt.first).q[0]);
  std::vector<double> errs;
  for (const auto& pt : pts) errs.push_back(MaxDiff(Flat(rollout(pt.first)), pt.second));
  std::sort(errs.begin(), errs.end());
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(pts.size()));
  state.counters["terminal_err"] = errs[errs.size() / 2];
  state.counters["terminal_err_p90"] = errs[errs.size() * 9 / 10];
  state.counters["terminal_err_max"] = errs.back();
  state.counters["steps"] = n;
  state.counters["case_b"] = which;
}
BENCHMARK_TEMPLATE(BM_BoxAccuracy, Rk4Scheme)->Args({0, 700})->Args({1, 700})->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_BoxAccuracy, Rk6Scheme)->Args({0, 160})->Args({1, 160})->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_BoxAccuracy, Dop853Scheme)
    ->Args({0, 60})
    ->Args({0, 80})
    ->Args({0, 120})
    ->Args({1, 80})
    ->Unit(benchmark::kMicrosecond);

// The reference integrator over longer horizons (torque zero after tf). Accuracy: after tf the
// arm coasts, so E must stay constant; energy_drift = |E(end) - E(tf)|.
void BM_ReferenceVsHorizon(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  const Case& c = p.problem_case();
  const double horizon_s = static_cast<double>(state.range(0));
  const JointHarmonics<double> h = c.layout.ExpandJoints(kPaperThetaA.data());
  const std::vector<double> x0 = Flat(StartOf(c));
  ChainReferenceRun run;
  for (auto _ : state)
    benchmark::DoNotOptimize(run = SimulateChainReference(c.model, h, x0, horizon_s, 0.0, p.reference_options()));
  state.counters["terminal_err"] = MaxDiff(run.at_tf, ReferenceTerminal(p, kPaperThetaA));
  state.counters["energy_drift"] = std::abs(p.KineticEnergy(run.at_end) - p.KineticEnergy(run.at_tf));
  state.counters["horizon_s"] = horizon_s;
}
BENCHMARK(BM_ReferenceVsHorizon)->Arg(2)->Arg(5)->Arg(10)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);

// Suite-style throughput: every benchmark thread evaluates its own stream of swarm points, as
// independent runs of a suite would. items_per_second is summed over threads.
void BM_SuiteThroughput(benchmark::State& state) {
  const SteeringProblem& p = ProblemA();
  const auto swarm = Swarm(p, 40, 7 + state.thread_index());
  for (auto _ : state)
    for (const auto& x : swarm) benchmark::DoNotOptimize(p.Fitness(x));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(swarm.size()));
}
BENCHMARK(BM_SuiteThroughput)->Threads(1)->Threads(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace pendubench

BENCHMARK_MAIN();
