#include "optimizers/pagmo_adapter.h"

#include <cmath>
#include <exception>
#include <random>
#include <vector>

#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

namespace pendubench {
namespace {

// Every member at the same point: no algorithm here can leave it (DE's differences are zero,
// CMA-ES's and xNES's step has collapsed), so further generations only spend budget.
bool Collapsed(const pagmo::population& pop) {
  const auto& xs = pop.get_x();
  for (const auto& x : xs)
    if (x != xs.front()) return false;
  return true;
}

}  // namespace

pagmo::vector_double ObjectiveUdp::fitness(const pagmo::vector_double& x) const {
  if (should_stop_ && (*should_stop_)()) throw StopEvolve{};
  const double f = objective_->Evaluate(x);
  return {std::isfinite(f) ? f : Problem::kFailureFitness};
}

std::pair<pagmo::vector_double, pagmo::vector_double> ObjectiveUdp::get_bounds() const {
  const Bounds box = objective_->bounds();
  return {box.lower, box.upper};
}

SearchOutcome SearchPagmo(Objective& objective, const RunContext& run, const PagmoRunSpec& spec,
                          const PagmoAlgorithmMaker& make) {
  try {
    const int n = objective.dimension();
    const Bounds box = objective.bounds();
    std::mt19937_64 rng(run.seed);
    const auto algorithm_seed = static_cast<unsigned>(rng() >> 32);
    const auto population_seed = static_cast<unsigned>(rng() >> 32);
    // single_call: the stop test run before each evaluation inside the one evolve call.
    long evaluations = 0, generation = 0, since_improvement = 0;
    double best = Problem::kFailureFitness;
    Status stop_status = Status::kBudgetExhausted;
    std::string stop_message;
    const std::function<bool()> should_stop = [&] {
      if (objective.Stop()) return true;
      if (evaluations > 0 && evaluations % spec.population_size == 0) {  // a generation just ended
        ++generation;
        if (objective.best_ft() < best) {
          best = objective.best_ft();
          since_improvement = 0;
        } else if (spec.stall_generations > 0 && ++since_improvement >= spec.stall_generations) {
          stop_status = Status::kStalled;
          stop_message = "no improvement in " + std::to_string(spec.stall_generations) + " generations";
          return true;
        }
      }
      ++evaluations;
      return false;
    };
    const unsigned generations = !spec.single_call          ? 1u
                                 : spec.max_generations > 0 ? static_cast<unsigned>(spec.max_generations)
                                                            : ~0u;
    pagmo::algorithm algorithm = make(algorithm_seed, generations);
    pagmo::population pop(pagmo::problem(ObjectiveUdp(&objective, spec.single_call ? &should_stop : nullptr)), 0u,
                          population_seed);

    // The initial population: uniform in the box, one parallel batch.
    std::vector<std::vector<double>> xs(spec.population_size, std::vector<double>(n));
    for (auto& x : xs)
      for (int j = 0; j < n; ++j) x[j] = box.lower[j] + Uniform01(rng()) * (box.upper[j] - box.lower[j]);
    std::vector<double> ft(xs.size());
    objective.EvaluateBatch(xs, ft);
    bool any_finite = false;
    for (size_t i = 0; i < xs.size(); ++i) {
      any_finite = any_finite || ft[i] < Problem::kFailureFitness;
      pop.push_back(xs[i], {std::isfinite(ft[i]) ? ft[i] : Problem::kFailureFitness});
    }
    if (!any_finite) return SearchOutcome{Status::kNumericalFailure, "every point of the initial population failed"};

    best = objective.best_ft();
    if (spec.single_call) {
      try {
        pop = algorithm.evolve(pop);
      } catch (const StopEvolve&) {
        return SearchOutcome{stop_status, stop_message};
      }
      return SearchOutcome{Status::kStalled, "generation limit reached"};
    }
    while (!objective.Stop()) {
      if (spec.max_generations > 0 && generation >= spec.max_generations)
        return SearchOutcome{Status::kStalled, "generation limit reached"};
      pop = algorithm.evolve(pop);  // one generation (gen = 1, memory on where pagmo has it)
      ++generation;
      if (objective.best_ft() < best) {
        best = objective.best_ft();
        since_improvement = 0;
      } else if (spec.stall_generations > 0 && ++since_improvement >= spec.stall_generations) {
        return SearchOutcome{Status::kStalled,
                             "no improvement in " + std::to_string(spec.stall_generations) + " generations"};
      }
      if (!objective.Stop() && Collapsed(pop))
        return SearchOutcome{Status::kStalled, "population collapsed to a single point"};
    }
    return SearchOutcome{Status::kBudgetExhausted, ""};
  } catch (const std::exception& e) {
    return SearchOutcome{Status::kBackendError, spec.name + ": pagmo: " + e.what()};
  }
}

}  // namespace pendubench
