#include "optimizers/portfolio.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <tuple>

#include "core/format.h"
#include "optimizers/backends.h"
#include "optimizers/inner.h"

namespace pendubench {
namespace {

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// The radical inverse of k in base b: the k-th Halton coordinate.
double RadicalInverse(long k, int b) {
  double x = 0, f = 1.0 / b;
  for (; k > 0; k /= b, f /= b) x += f * static_cast<double>(k % b);
  return x;
}

std::vector<int> FirstPrimes(size_t count) {
  std::vector<int> primes;
  for (int c = 2; primes.size() < count; ++c)
    if (std::none_of(primes.begin(), primes.end(), [c](int p) { return c % p == 0; })) primes.push_back(c);
  return primes;
}

// METHOD.joints: "N", "-N", "N-" or "A-B" -> [least, most]; throws OptionError naming the key.
std::pair<int, int> ParseJoints(const std::string& key, const std::string& text) {
  const auto fail = [&]() -> std::pair<int, int> {
    throw OptionError("portfolio: option '" + key + "' = '" + text +
                      "': expected N, -N (at most N), N- (at least N) or A-B: arm sizes in joints, >= 1");
  };
  const auto number = [&](const std::string& s) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 3) fail();
    return std::stoi(s);
  };
  const size_t dash = text.find('-');
  if (dash == std::string::npos) {
    const int n = number(text);
    return n >= 1 ? std::pair{n, n} : fail();
  }
  const std::string a = text.substr(0, dash), b = text.substr(dash + 1);
  if (a.empty() && b.empty()) return fail();
  const int least = a.empty() ? 1 : number(a), most = b.empty() ? std::numeric_limits<int>::max() : number(b);
  return least >= 1 && least <= most ? std::pair{least, most} : fail();
}

// The portfolio's own keys of one method (METHOD.joints, METHOD.turns, METHOD.attempt_cost), parsed
// as every option is; every other METHOD.KEY is the method's own.
struct MethodKeys {
  std::string joints;       // absent: every arm
  int turns = 1;            // attempts in a row each cycle
  double attempt_cost = 0;  // per free parameter; set to the portfolio's before the keys apply

  static const OptionFields<MethodKeys>& Fields() {
    static const auto* fields = [] {
      auto* f = new OptionFields<MethodKeys>;
      f->Add("joints", &MethodKeys::joints, "the arms the method takes part on")
          .Add("turns", &MethodKeys::turns, "attempts in a row each cycle")
          .Add("attempt_cost", &MethodKeys::attempt_cost, "cost cap of one attempt, per free parameter");
      return f;
    }();
    return *fields;
  }
};

// An arm's joints: half its state (q, q'); 0 for a problem that offers no shooting segments (no arm).
int Joints(const Problem& problem) {
  const ShootingSegments* s = problem.segments();
  return s ? s->state_size() / 2 : 0;
}

}  // namespace

const OptionMap& PortfolioOptions::DefaultMethodSettings() {
  static const auto* settings = new OptionMap{
      {"nlopt.ld_slsqp.eq.joints", "-2"},
      {"nlopt.ld_slsqp.eq.attempt_cost", "200"},
      {"nlopt.ld_slsqp.eq.turns", "4"},
      {"ceres.lm.multiple_shooting.joints", "-2"},
      {"ceres.lm.multiple_shooting.turns", "2"},
      {"ceres.lm.multiple_shooting.function_tolerance", "1e-2"},
      {"ceres.lm.multiple_shooting.attempt_cost", "100"},
      {"ceres.lm.multiple_shooting.segments", "6"},
  };
  return *settings;
}

const OptionFields<PortfolioOptions>& PortfolioOptions::Fields() {
  using O = PortfolioOptions;
  static const auto* fields = [] {
    auto* f = new OptionFields<O>;
    std::string settings;
    for (const auto& [key, value] : DefaultMethodSettings())
      settings += (settings.empty() ? "" : ", ") + key + " = " + value;
    f->Add("methods", &O::methods,
           "registered local methods cycled through, comma-separated (the default comes with " + settings + ")")
        .Add("attempt_cost", &O::attempt_cost,
             "rollout cost one local solve may spend before the next start, per free parameter")
        .Add("segments", &O::segments,
             "shooting segments of the multiple-shooting methods per joint (rounded; METHOD.segments wins)")
        .Add("amplitude_floor", &O::amplitude_floor,
             "starts keep every amplitude at least this fraction of its bound from zero (0: anywhere)")
        .Add("starts", &O::starts, "the start sequence: Halton with a seeded rotation, or seeded uniform",
             {"halton", "uniform"})
        .Add("frequency", &O::frequency, "starts uniform in the frequency w or in the period 2 pi / w", {"w", "period"})
        .Add("screen", &O::screen,
             "candidate starts per attempt, rolled out as one batch: it starts from the one of least |c|^2, the "
             "terminal conditions (1: no screening)");
    return f;
  }();
  return *fields;
}

void PortfolioOptions::Validate() const {
  Require(!SplitList(methods).empty(), "portfolio", "methods", "must name at least one registered local method");
  Require(std::isfinite(attempt_cost) && attempt_cost >= 1, "portfolio", "attempt_cost",
          "must be a number >= 1 (rollout cost per free parameter)");
  Require(std::isfinite(segments) && segments > 0 && segments <= 100, "portfolio", "segments",
          "must be a number in (0, 100] (segments per joint)");
  Require(screen >= 1 && screen <= 4096, "portfolio", "screen", "must be an integer in 1..4096");
  Require(amplitude_floor >= 0 && amplitude_floor < 1, "portfolio", "amplitude_floor", "must be in [0, 1)");
}

Portfolio::Portfolio(PortfolioOptions options, OptionMap method_options) : options_(std::move(options)) {
  options_.Validate();
  names_ = SplitList(options_.methods);
  for (const std::string& name : names_) MakeInner("portfolio", "methods", name, {}, true);  // names checked
  std::vector<std::string> longest_first = names_;
  std::sort(longest_first.begin(), longest_first.end(),
            [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
  std::map<std::string, OptionMap> own;
  for (const std::string& name : longest_first)
    if (!own.count(name)) own[name] = TakePrefixed(&method_options, name);
  if (!method_options.empty())
    throw OptionError(
        "portfolio: unknown option '" + method_options.begin()->first +
        "'; allowed: methods, attempt_cost, segments, amplitude_floor, starts, frequency, screen, or METHOD.KEY for a "
        "METHOD in methods (" +
        options_.methods + ")");
  for (const std::string& name : names_) {
    OptionMap o = own[name], keys;
    for (const OptionDoc& d : MethodKeys::Fields().Describe(MethodKeys{}))
      if (const auto it = o.find(d.name); it != o.end()) {
        keys.insert(*it);
        o.erase(it);
      }
    MethodKeys k;
    k.attempt_cost = options_.attempt_cost;
    const std::string who = "portfolio." + name;
    MethodKeys::Fields().Apply(who, keys, &k);
    Require(k.turns >= 1 && k.turns <= 1000, who, "turns", "must be in 1..1000");
    Require(k.attempt_cost >= 1, who, "attempt_cost", "must be >= 1 (rollout cost per free parameter)");
    Plan plan{1, std::numeric_limits<int>::max(), k.turns, k.attempt_cost};
    if (keys.count("joints")) std::tie(plan.least, plan.most) = ParseJoints(name + ".joints", k.joints);
    plans_.push_back(plan);
    method_options_.push_back(o);
    methods_.push_back(MakeInner("portfolio", name, name, o, true));
  }
}

int Portfolio::SegmentsFor(int joints) const {
  return std::max(1, static_cast<int>(std::lround(options_.segments * joints)));
}

std::vector<std::unique_ptr<Optimizer>> Portfolio::MethodsFor(int joints) const {
  std::vector<std::unique_ptr<Optimizer>> methods;
  for (size_t m = 0; m < names_.size(); ++m) {
    OptionMap o = method_options_[m];
    const auto& docs = FindOptimizer(names_[m]).options;
    const bool shoots = std::any_of(docs.begin(), docs.end(), [](const OptionDoc& d) { return d.name == "segments"; });
    if (joints > 0 && (joints < plans_[m].least || joints > plans_[m].most)) {  // 0: not an arm
      methods.push_back(nullptr);
      continue;
    }
    if (shoots && !o.count("segments")) o["segments"] = std::to_string(SegmentsFor(joints));
    methods.push_back(MakeInner("portfolio", names_[m], names_[m], o, true));
  }
  return methods;
}

std::vector<size_t> Portfolio::Usable(const std::vector<std::unique_ptr<Optimizer>>& methods, const Problem& problem,
                                      const Budget& budget) const {
  std::vector<size_t> usable;
  for (size_t m = 0; m < methods.size(); ++m) {
    if (!methods[m]) continue;
    try {
      methods[m]->CheckSetup(problem, budget);
      usable.push_back(m);
    } catch (const OptionError&) {
      // this problem lacks what the method needs (e.g. shooting segments): the others go on
    }
  }
  return usable;
}

void Portfolio::CheckSetup(const Problem& problem, const Budget& budget) const {
  Require(budget.max_cost > 0 || budget.max_wall_s > 0, "portfolio", "attempt_cost",
          "needs a cost or wall budget (nothing else ends the attempts)");
  Require(!Usable(MethodsFor(Joints(problem)), problem, budget).empty(), "portfolio", "methods",
          "none of " + options_.methods + " can take this problem (" +
              (Joints(problem) > 0 ? "an arm of " + std::to_string(Joints(problem)) +
                                         " joints; METHOD.joints says on which arms a method takes part"
                                   : std::string("it offers no shooting segments: name methods without them, e.g. "
                                                 "nlopt.ld_slsqp.eq")) +
              ")");
}

long Portfolio::MaxBatchCost(int dimension) const {
  long most = 0;
  for (const auto& m : methods_) most = std::max(most, m->MaxBatchCost(dimension));
  return most;
}

std::vector<double> Portfolio::Start(const Problem& problem, uint64_t seed, long k) const {
  const Bounds box = problem.bounds();
  const std::vector<std::string> names = problem.parameter_names();
  const size_t n = box.lower.size();
  std::mt19937_64 rng(HashStrings({"portfolio", std::to_string(seed)}));
  std::vector<double> u(n);
  for (double& v : u) v = Uniform01(rng());  // the seeded rotation
  if (options_.starts == "uniform") {
    std::mt19937_64 draw(HashStrings({"portfolio", std::to_string(seed), std::to_string(k)}));
    for (double& v : u) v = Uniform01(draw());
  } else {
    const std::vector<int> primes = FirstPrimes(n);
    for (size_t j = 0; j < n; ++j) u[j] = std::fmod(u[j] + RadicalInverse(k + 1, primes[j]), 1.0);
  }
  std::vector<double> x(n);
  for (size_t j = 0; j < n; ++j) {
    const double lo = box.lower[j], hi = box.upper[j];
    const bool amplitude = !names[j].empty() && names[j][0] == 'A' && lo < 0 && hi > 0;
    if (names[j] == "w" && options_.frequency == "period" && lo > 0) {
      const double t_lo = 1 / hi, t_hi = 1 / lo;  // uniform in 1 / w
      x[j] = std::clamp(1 / (t_lo + u[j] * (t_hi - t_lo)), lo, hi);
      continue;
    }
    if (!amplitude || options_.amplitude_floor == 0) {
      x[j] = lo + u[j] * (hi - lo);
      continue;
    }
    // Lower half: negative, upper half: positive; magnitude in [floor, 1] of that side's bound.
    const double side = u[j] < 0.5 ? lo : hi, t = std::fmod(2 * u[j], 1.0);
    x[j] = side * (options_.amplitude_floor + (1 - options_.amplitude_floor) * t);
  }
  return x;
}

std::vector<double> Portfolio::AttemptStart(Objective& objective, const RunContext& run, long attempt) const {
  const long first = attempt * options_.screen;
  // Never past the budget: where less is left, fewer candidates (the budget is about to stop the run).
  const long count = std::min<long>(options_.screen, std::max(1L, objective.remaining_rollouts()));
  std::vector<std::vector<double>> candidates;
  for (long j = first; j < first + count; ++j)
    candidates.push_back(j == 0 ? *run.start : Start(objective.problem(), run.seed, j - 1));
  if (candidates.size() == 1) return candidates[0];
  // Ranked by |c|^2, the terminal conditions at equal weight (the fitness weighs the angles' errors
  // by beta, 1e-3 on the paper's cases, and would favour starts that end still but far away).
  const size_t m = static_cast<size_t>(objective.problem().num_constraints());
  std::vector<double> c(m * candidates.size()), ft(candidates.size()), score(candidates.size());
  objective.ConstraintsBatch(candidates, c, ft);
  for (size_t i = 0; i < candidates.size(); ++i) {
    double sum = 0;
    for (size_t r = 0; r < m; ++r) sum += c[i * m + r] * c[i * m + r];
    score[i] = std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();  // a failed rollout: last
  }
  size_t best = 0;
  for (size_t i = 1; i < score.size(); ++i)
    if (score[i] < score[best]) best = i;
  return candidates[best];
}

SearchOutcome Portfolio::Search(Objective& objective, const RunContext& run) const {
  const int dimension = objective.problem().num_parameters();
  const std::vector<std::unique_ptr<Optimizer>> methods = MethodsFor(Joints(objective.problem()));
  const std::vector<size_t> usable = Usable(methods, objective.problem(), objective.budget());
  long attempts = 0;
  std::vector<long> per_method(methods.size(), 0);
  std::vector<size_t> cycle;  // each usable method, as many turns in a row as it takes
  for (size_t m : usable) cycle.insert(cycle.end(), static_cast<size_t>(plans_[m].turns), m);
  Result last;
  while (!objective.Stop()) {
    const size_t m = cycle[static_cast<size_t>(attempts) % cycle.size()];
    RunContext inner;
    inner.seed = HashStrings({"portfolio", std::to_string(run.seed), std::to_string(attempts)});
    inner.verify = false;
    inner.start = AttemptStart(objective, run, attempts);
    if (objective.Stop()) break;  // the screening spent the budget or reached the target
    const long cost_before = objective.cost();
    // An attempt's cap counts the problem's rollouts (attempt_cost per free parameter), so an attempt
    // is the same search at every fidelity; the run's budget counts base rollouts.
    objective.set_phase_cost_limit(cost_before + objective.rollout_weight() *
                                                     std::max(1L, std::lround(plans_[m].attempt_cost * dimension)));
    last = methods[m]->Run(objective, inner);
    objective.set_phase_cost_limit(0);
    ++attempts;
    ++per_method[m];
    if (objective.cost() == cost_before)
      return {Status::kBackendError, names_[m] + " made no evaluation: " + last.message};
  }
  std::string message = std::to_string(attempts) + " attempts (";
  for (size_t m = 0; m < methods.size(); ++m)
    message += (m ? ", " : "") + std::to_string(per_method[m]) + " " + names_[m];
  message += "); last: " + last.message;
  return {Status::kBudgetExhausted, message, static_cast<int>(attempts), last.backend_reason};
}

void RegisterPortfolio() {
  OptimizerInfo info;
  info.name = "portfolio";
  info.description = "short constrained local solves from seeded space-filling starts, cycling methods, to eps0";
  info.family = "meta";
  info.uses_gradient = true;
  info.uses_constraints = true;
  info.local = true;
  info.serial_only = true;  // its default methods include Ipopt (MUMPS: one solve at a time per process)
  info.options = PortfolioOptions::Fields().Describe(PortfolioOptions{});
  RegisterOptimizer(info, [](const OptionMap& values) {
    OptionMap own = values, methods;
    for (auto it = own.begin(); it != own.end();) {  // METHOD.KEY entries: every key with a dot
      if (it->first.find('.') != std::string::npos) {
        methods.insert(*it);
        it = own.erase(it);
      } else {
        ++it;
      }
    }
    PortfolioOptions o;
    PortfolioOptions::Fields().Apply("portfolio", own, &o);
    if (!own.count("methods"))  // the default list comes with its settings, each overridable
      for (const auto& [key, value] : PortfolioOptions::DefaultMethodSettings()) methods.emplace(key, value);
    return std::make_unique<Portfolio>(o, methods);
  });
}

}  // namespace pendubench
