#include "core/fidelity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <numeric>
#include <random>
#include <vector>

#include "core/chain_problem.h"
#include "core/format.h"
#include "core/random.h"
#include "core/reference.h"

namespace pendubench {
namespace {

// Every number that decides the choice, exactly (hexadecimal floating point).
std::string Key(const Case& c) {
  std::string key;
  char buf[64];
  auto add = [&](double v) {
    std::snprintf(buf, sizeof buf, "%a,", v);
    key += buf;
  };
  key += std::to_string(c.links()) + "|";
  for (int i = 0; i < c.links(); ++i)
    for (int k = 0; k < c.links(); ++k) add(c.model.mu[i][k]);
  for (int i = 0; i < c.links(); ++i) add(c.model.length_m[i]);
  key += "|";
  for (int j : c.model.passive) key += std::to_string(j) + ",";
  key += "|";
  for (double v : c.start_q) add(v);
  for (double v : c.start_dq) add(v);
  for (double v : c.target_q) add(v);
  key += "|" + std::to_string(c.layout.harmonics()) + "|";
  for (const ParameterSpec& p : c.layout.parameters()) {
    key += p.free ? "f" : "x";
    add(p.value);
    add(p.lower);
    add(p.upper);
  }
  add(c.integrator.rtol);
  add(c.integrator.atol);
  return key;
}

double StateError(std::span<const double> a, std::span<const double> b) {
  double e = 0;
  for (size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return std::isnan(e) ? std::numeric_limits<double>::infinity() : e;
}

FidelityChoice Measure(const Case& base_case) {
  FidelityChoice out;
  out.automatic = true;
  Case c = base_case;
  c.integrator.steps = IntegratorSettings::kBaseSteps;
  const int n = 2 * c.links();
  const Bounds box = c.layout.bounds();
  const int dim = c.layout.num_free();

  // 1. Seeded points of the box; keep the kPoints of least |c|^2 by the base model.
  std::mt19937_64 rng(HashStrings({"fidelity"}));
  std::vector<std::vector<double>> points(fidelity::kScreened, std::vector<double>(dim));
  // w enters as the period 2 pi / w drawn uniformly (the slow motions far targets need, where a
  // step is longest, as often as the fast ones); every other parameter uniformly in its bounds.
  const bool w_free = c.layout.parameters()[0].free;
  for (auto& p : points) {
    for (int j = 0; j < dim; ++j) p[j] = box.lower[j] + Uniform01(rng()) * (box.upper[j] - box.lower[j]);
    if (w_free) {
      const double t_lo = 2 * M_PI / box.upper[0], t_hi = 2 * M_PI / box.lower[0];
      p[0] = 2 * M_PI / (t_lo + Uniform01(rng()) * (t_hi - t_lo));
    }
  }
  const auto base = MakeChainSteering(c, SimdPath::kScalar);
  std::vector<double> cs(static_cast<size_t>(n) * points.size()), ft(points.size());
  base->ConstraintsBatch(points, cs, ft, BestSimdPath());
  std::vector<double> norm(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    double s = 0;
    for (int k = 0; k < n; ++k) s += cs[i * n + k] * cs[i * n + k];
    norm[i] = std::isfinite(s) ? s : std::numeric_limits<double>::infinity();
  }
  std::vector<size_t> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return norm[a] < norm[b]; });

  // 2. Their reference terminal states (the verification's reported method).
  ReferenceOptions ref;
  ref.method = ReferenceMethod::kAdams;
  ref.rtol = c.integrator.rtol;
  ref.atol = c.integrator.atol;
  std::vector<double> x0(c.start_q);
  x0.insert(x0.end(), c.start_dq.begin(), c.start_dq.end());
  std::vector<std::vector<double>> chosen, reference;
  for (size_t i = 0; i < order.size() && static_cast<int>(chosen.size()) < fidelity::kPoints; ++i) {
    const std::vector<double>& p = points[order[i]];
    if (!std::isfinite(norm[order[i]])) break;
    const ChainReferenceRun run = SimulateChainReference(c.model, c.layout.ExpandJoints(p.data()), x0, 0.0, 0.0, ref);
    if (!run.ok) continue;
    chosen.push_back(p);
    reference.push_back(run.at_tf);
  }
  out.points = static_cast<int>(chosen.size());
  if (chosen.empty()) {  // nothing to measure against: the base fidelity, said to be unmet
    out.met = false;
    return out;
  }

  // 3. The first rung that agrees with the reference everywhere to kTolerance.
  std::vector<double> x(n);
  for (size_t r = 0; r < fidelity::kLadder.size(); ++r) {
    Case rung = c;
    rung.integrator.steps = fidelity::kLadder[r] * IntegratorSettings::kBaseSteps;
    const auto fast = r == 0 ? nullptr : MakeChainSteering(rung, SimdPath::kScalar);
    const ChainSteering& model = r == 0 ? *base : *fast;
    std::vector<double> errors;
    for (size_t i = 0; i < chosen.size(); ++i) {
      model.Terminal(chosen[i], x);
      errors.push_back(StateError(x, reference[i]));
    }
    std::sort(errors.begin(), errors.end());
    const double e = errors[std::min(errors.size() - 1, (errors.size() * fidelity::kQuantilePercent) / 100)];
    if (r == 0) out.base_error = e;
    out.steps = rung.integrator.steps;
    out.error = e;
    if (e <= fidelity::kTolerance) return out;
  }
  // No rung agrees: the calibration points are motions no affordable step count follows (their
  // error at the last rung is out.error), not the near-solution motions the choice is for. The base
  // steps, and the run's refinement answers for the solutions that need more.
  out.met = false;
  out.steps = IntegratorSettings::kBaseSteps;
  return out;
}

}  // namespace

int RolloutWeight(int steps) {
  return std::max(1, (steps + IntegratorSettings::kBaseSteps - 1) / IntegratorSettings::kBaseSteps);
}

int FidelityChoice::weight() const { return RolloutWeight(steps); }

std::string FidelityChoice::Describe() const {
  std::string s = std::to_string(steps) + " steps (";
  if (!automatic) {
    s += "case file [integrator] steps";
  } else {
    const std::string at =
        std::to_string(fidelity::kQuantilePercent) + "% of " + std::to_string(points) + " calibration points";
    if (met)
      s += "automatic: error " + FormatNumber(error, NumberStyle::kScientific, 1) + " against the reference at " + at +
           "; " + FormatNumber(base_error, NumberStyle::kScientific, 1) + " at " +
           std::to_string(IntegratorSettings::kBaseSteps);
    else
      s += "automatic: no rung within " + FormatNumber(fidelity::kTolerance) + " of the reference at " + at + " (" +
           FormatNumber(error, NumberStyle::kScientific, 1) + " at " +
           std::to_string(fidelity::kLadder.back() * IntegratorSettings::kBaseSteps) + ", " +
           FormatNumber(base_error, NumberStyle::kScientific, 1) + " at " +
           std::to_string(IntegratorSettings::kBaseSteps) + "): the base steps, refined in the run";
  }
  if (refinements > 0) s += "; refined " + std::to_string(refinements) + "x at false targets";
  return s + "; a rollout counts " + std::to_string(weight()) + ")";
}

FidelityChoice ChooseFidelity(const Case& c) {
  if (c.integrator.steps > 0) {
    FidelityChoice f;
    f.steps = c.integrator.steps;
    f.automatic = false;
    return f;
  }
  static std::mutex mutex;
  static std::map<std::string, FidelityChoice> cache;
  const std::string key = Key(c);
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  const FidelityChoice f = Measure(c);
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() > 4096) cache.clear();  // bounded: suites of many instances
  return cache.emplace(key, f).first->second;
}

}  // namespace pendubench
