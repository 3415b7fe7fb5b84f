#include "core/objective.h"

#include "core/polish.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <ctime>
#include <functional>
#include <limits>
#include <stdexcept>

namespace pendubench {
namespace {

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double SumSquares(std::span<const double> r) {
  double s = 0;
  for (double v : r) s += v * v;
  return std::isfinite(s) ? s : Problem::kFailureFitness;
}

}  // namespace

const char* ToString(StopReason r) {
  switch (r) {
    case StopReason::kNone: return "none";
    case StopReason::kTargetReached: return "target_reached";
    case StopReason::kCostExhausted: return "cost_exhausted";
    case StopReason::kWallTimeExhausted: return "wall_time_exhausted";
  }
  return "?";
}

Objective::Objective(const Problem& problem, Budget budget, ThreadPool* pool)
    : problem_(&problem),
      budget_(budget),
      pool_(pool),
      derivative_weight_(problem.num_parameters() + 1),
      rollout_weight_(std::max(1, problem.rollout_weight())),
      stop_ft_(budget.target_ft),
      start_(std::chrono::steady_clock::now()),
      cpu_start_s_(ProcessCpuSeconds()) {
  trace_.reserve(64);
}

double Objective::wall_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Objective::cpu_s() const { return ProcessCpuSeconds() - cpu_start_s_; }

StopReason Objective::stop_reason() const {
  if (target_confirmed_) return StopReason::kTargetReached;
  if (budget_.max_cost > 0 && cost() >= budget_.max_cost) return StopReason::kCostExhausted;
  if (phase_cost_limit_ > 0 && cost() >= phase_cost_limit_) return StopReason::kCostExhausted;
  if (budget_.max_wall_s > 0 && wall_s() >= budget_.max_wall_s) return StopReason::kWallTimeExhausted;
  return StopReason::kNone;
}

long Objective::remaining_cost() const {
  long limit = budget_.max_cost > 0 ? budget_.max_cost : LONG_MAX;
  if (phase_cost_limit_ > 0) limit = std::min(limit, phase_cost_limit_);
  if (limit == LONG_MAX) return LONG_MAX;
  return std::max(0L, limit - cost());
}

long Objective::remaining_rollouts() const {
  const long left = remaining_cost();
  return left == LONG_MAX ? LONG_MAX : left / rollout_weight_;
}

namespace {

// The problem's segments, or std::logic_error; boundaries checked to cover the grid once. Boundaries
// on the grid of a coarser fidelity the run had (`grids`: a method that set them up before the
// Objective refined the problem) are scaled to the current grid, a whole multiple of theirs.
const ShootingSegments& SegmentsOf(const Problem& problem, std::span<const int> boundaries,
                                   const std::vector<int>& grids, std::vector<int>* scaled) {
  const ShootingSegments* segments = problem.segments();
  if (!segments) throw std::logic_error("Objective: the problem offers no shooting segments");
  const int steps = segments->steps();
  const int given = boundaries.empty() ? -1 : boundaries.back();
  const bool coarser = given != steps && std::find(grids.begin(), grids.end(), given) != grids.end();
  if (boundaries.size() < 2 || boundaries.front() != 0 || (given != steps && !coarser))
    throw std::invalid_argument("Objective: segment boundaries must run from 0 to the grid's steps");
  scaled->assign(boundaries.begin(), boundaries.end());
  if (coarser)
    for (int& b : *scaled) b *= steps / given;
  return *segments;
}

}  // namespace

bool Objective::ChainSegments(std::span<const double> theta, std::span<const int> boundaries, std::span<double> ends) {
  std::vector<int> grid;
  const ShootingSegments& segments = SegmentsOf(*problem_, boundaries, coarse_grids_, &grid);
  boundaries = grid;
  const size_t s = segments.state_size(), k = boundaries.size() - 1;
  if (ends.size() != k * s) throw std::invalid_argument("Objective::ChainSegments: ends has the wrong size");
  std::vector<double> x = segments.initial_state();
  bool ok = true;
  for (size_t i = 0; i < k && ok; ++i) {
    ok = segments.Segment(theta, x, boundaries[i], boundaries[i + 1], ends.subspan(i * s, s), {});
    x.assign(ends.begin() + static_cast<long>(i * s), ends.begin() + static_cast<long>((i + 1) * s));
  }
  Charge(1, 0);
  return ok;
}

bool Objective::Segments(std::span<const double> theta, std::span<const double> starts, std::span<const int> boundaries,
                         std::span<double> ends, std::span<double> jacobians) {
  std::vector<int> grid;
  const ShootingSegments& segments = SegmentsOf(*problem_, boundaries, coarse_grids_, &grid);
  boundaries = grid;
  const size_t s = segments.state_size(), k = boundaries.size() - 1, w = theta.size() + s;
  if (starts.size() != k * s || ends.size() != k * s || (!jacobians.empty() && jacobians.size() != k * s * w))
    throw std::invalid_argument("Objective::Segments: starts, ends or jacobians have the wrong size");
  bool ok = true;
  for (size_t i = 0; i < k && ok; ++i)
    ok = segments.Segment(theta, starts.subspan(i * s, s), boundaries[i], boundaries[i + 1], ends.subspan(i * s, s),
                          jacobians.empty() ? jacobians : jacobians.subspan(i * s * w, s * w));
  if (jacobians.empty()) {
    Charge(1, 0);
  } else {
    Charge(static_cast<long>(s), 1);
  }
  return ok;
}

void Objective::Record(std::span<const double> theta, double ft) {
  if (!(ft < best_ft_) && has_best()) return;
  best_ft_ = ft;
  best_theta_.assign(theta.begin(), theta.end());
  if (trace_.empty() || (ft < 0.9 * trace_.back().ft && trace_.size() < kMaxTrace - 1))
    trace_.push_back({rollouts_, derivative_rollouts_, cost(), wall_s(), ft});
  if (budget_.target_ft > 0 && !target_confirmed_ && ft <= stop_ft_) CheckTarget();
  if (budget_.target_ft > 0 && budget_.confirm_target && !target_confirmed_ && !polishing_ && ft > budget_.target_ft &&
      ft <= fidelity_check_ft_ && fidelity_checks_ < kMaxFidelityChecks)
    CheckFidelity();
}

// Before the fast figure reaches the target: is the fast model still right where the search is
// heading? A point of ft kFidelityCheckFt is near a rest at the target; the fast model that is far
// from the reference there would lead the search into a false target.
void Objective::CheckFidelity() {
  ++fidelity_checks_;
  fidelity_check_ft_ = 1e-3 * best_ft_;  // the next check a few decades lower
  const std::vector<double> theta = best_theta_;
  const TerminalReport fast = problem_->Evaluate(theta);
  Charge(1, 0);
  ChargeReferenceSolve();
  const TerminalReport reference = problem_->Verify(theta);
  if (Disagreement(fast, reference) > kRefineTolerance && Refine()) fidelity_check_ft_ = kFidelityCheckFt;
}

// Why: optimizers stop at the first point whose fast ft crosses the target, and where the fast
// integrator is least accurate (fast, large swings) the reference rejects it; a run that stopped
// there was lost although more search would have found a point the reference accepts.
void Objective::CheckTarget() {
  if (!budget_.confirm_target) {
    target_confirmed_ = true;
    return;
  }
  if (target_checks_ >= kMaxTargetChecks || polishing_) return;
  ++target_checks_;
  checked_theta_ = best_theta_;
  checked_report_ = problem_->Verify(best_theta_);
  const double t = budget_.target_ft;
  target_confirmed_ = Judge(checked_report_, t) == Verdict::kSuccess;
  if (target_confirmed_) return;
  stop_ft_ = 0.1 * best_ft_;
  const std::vector<double> theta = checked_theta_;
  const TerminalReport report = checked_report_;
  // A false target of the fast model: the polish may turn it into a verified solution.
  if (polish() && t == problem_->eps0()) {
    const PolishOutcome p = PolishOnReference(*this, theta, report);
    RecordPolish(p);
    if (p.success) {
      checked_theta_ = p.theta;
      checked_report_ = p.report;
      target_confirmed_ = true;
      return;
    }
  }
  // Where the fast terminal state itself disagrees with the reference, the fast model is too coarse
  // there: the search goes on at the next fidelity (Problem::Refined).
  if (Disagreement(problem_->Evaluate(theta), report) > kRefineTolerance) Refine();
}

double Objective::Disagreement(const TerminalReport& fast, const TerminalReport& reference) {
  if (!reference.ok || fast.q.size() != reference.q.size() || fast.dq.size() != reference.dq.size() || fast.q.empty())
    return 0;  // no terminal states to compare (a test problem) or a failed reference: no evidence
  double e = 0;
  for (size_t j = 0; j < fast.q.size(); ++j)
    e = std::max({e, std::abs(fast.q[j] - reference.q[j]), std::abs(fast.dq[j] - reference.dq[j])});
  return std::isnan(e) ? std::numeric_limits<double>::infinity() : e;
}

bool Objective::Refine() {
  std::unique_ptr<const Problem> finer = problem_->Refined();
  if (!finer) return false;
  if (const ShootingSegments* s = problem_->segments()) coarse_grids_.push_back(s->steps());
  refined_.push_back(std::move(finer));
  problem_ = refined_.back().get();
  rollout_weight_ = std::max(1, problem_->rollout_weight());
  // The best point's figure at the new fidelity (one rollout): the old one was the coarse model's.
  if (has_best()) {
    best_ft_ = problem_->Fitness(best_theta_);
    Charge(1, 0);
  }
  stop_ft_ = budget_.target_ft;
  return true;
}

void Objective::Charge(long rollouts, long derivative_rollouts) {
  rollouts_ += rollouts;
  derivative_rollouts_ += derivative_rollouts;
  cost_ += rollout_weight_ * (rollouts + derivative_weight_ * derivative_rollouts);
}

void Objective::RecordPolish(const PolishOutcome& p) {
  polish_steps_ += p.steps;
  polish_cost_ += p.cost;
  if (p.success) {
    polished_ = true;
    polished_theta_ = p.theta;
    polished_report_ = p.report;
  }
}

const TerminalReport* Objective::checked_report(std::span<const double> theta) const {
  if (target_checks_ == 0 || !std::equal(theta.begin(), theta.end(), checked_theta_.begin(), checked_theta_.end()))
    return nullptr;
  return &checked_report_;
}

void Objective::CloseTrace() {
  if (!has_best()) return;
  if (!trace_.empty() && trace_.back().cost == cost()) {
    trace_.back().ft = best_ft_;
    return;
  }
  trace_.push_back({rollouts_, derivative_rollouts_, cost(), wall_s(), best_ft_});
}

double Objective::Evaluate(std::span<const double> theta) {
  const double ft = problem_->Fitness(theta);
  Charge(1, 0);
  Record(theta, ft);
  return ft;
}

namespace {

// batch(points, first) over work items of one SIMD batch each (padded by the problem), serially or on
// the pool; every value equals the point's own, so the grouping, the lane width and the thread count
// do not change a number.
template <typename F>
void InBatches(const Problem& problem, ThreadPool* pool, std::span<const std::vector<double>> thetas, F&& batch) {
  const size_t n = thetas.size(), lanes = static_cast<size_t>(std::max(1, problem.batch_lanes()));
  const int items = static_cast<int>((n + lanes - 1) / lanes);
  auto one = [&](int k) {
    const size_t first = static_cast<size_t>(k) * lanes;
    batch(thetas.subspan(first, std::min(lanes, n - first)), first);
  };
  if (pool) {
    pool->ParallelFor(items, std::ref(one));  // a reference_wrapper: std::function stores it without a heap allocation
  } else {
    for (int k = 0; k < items; ++k) one(k);
  }
}

}  // namespace

void Objective::EvaluateBatch(std::span<const std::vector<double>> thetas, std::span<double> ft) {
  if (ft.size() != thetas.size()) throw std::invalid_argument("Objective::EvaluateBatch: ft and thetas differ in size");
  const bool scalar = problem_->batch_lanes() <= 1;  // then every work item is one point
  InBatches(*problem_, pool_, thetas, [&](std::span<const std::vector<double>> some, size_t first) {
    if (scalar) {
      ft[first] = problem_->Fitness(some[0]);
    } else {
      problem_->FitnessBatch(some, ft.subspan(first, some.size()));
    }
  });
  for (size_t i = 0; i < thetas.size(); ++i) {
    Charge(1, 0);
    Record(thetas[i], ft[i]);
  }
}

void Objective::ConstraintsBatch(std::span<const std::vector<double>> thetas, std::span<double> c,
                                 std::span<double> ft) {
  const size_t m = static_cast<size_t>(problem_->num_constraints());
  if (ft.size() != thetas.size() || c.size() != m * thetas.size())
    throw std::invalid_argument("Objective::ConstraintsBatch: one ft and num_constraints() c per point");
  InBatches(*problem_, pool_, thetas, [&](std::span<const std::vector<double>> some, size_t first) {
    problem_->ConstraintsBatch(some, c.subspan(first * m, some.size() * m), ft.subspan(first, some.size()));
  });
  for (size_t i = 0; i < thetas.size(); ++i) {
    Charge(1, 0);
    Record(thetas[i], ft[i]);
  }
}

bool Objective::Residuals(std::span<const double> theta, std::span<double> r) {
  const bool ok = problem_->Residuals(theta, r);
  Charge(1, 0);
  Record(theta, ok ? SumSquares(r) : Problem::kFailureFitness);
  return ok;
}

bool Objective::Jacobian(std::span<const double> theta, std::span<double> r, std::span<double> jacobian) {
  const bool ok = problem_->Jacobian(theta, r, jacobian);
  Charge(0, 1);
  Record(theta, ok ? SumSquares(r) : Problem::kFailureFitness);
  return ok;
}

bool Objective::Constraints(std::span<const double> theta, std::span<double> c) {
  double ft = Problem::kFailureFitness;
  const bool ok = problem_->Constraints(theta, c, &ft);
  Charge(1, 0);
  Record(theta, ok ? ft : Problem::kFailureFitness);
  return ok;
}

bool Objective::ConstraintJacobian(std::span<const double> theta, std::span<double> c, std::span<double> jacobian) {
  double ft = Problem::kFailureFitness;
  const bool ok = problem_->ConstraintJacobian(theta, c, jacobian, &ft);
  Charge(0, 1);
  Record(theta, ok ? ft : Problem::kFailureFitness);
  return ok;
}

}  // namespace pendubench
