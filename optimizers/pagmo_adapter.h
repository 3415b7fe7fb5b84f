// The bridge to pagmo 2: a user-defined problem whose fitness goes through the Objective, and the
// evolve loop every pagmo algorithm shares. The loop evaluates the initial population itself, as one
// Objective::EvaluateBatch (in parallel over the pool), then calls evolve one generation at a time
// and looks at objective.Stop() between generations, so a run overshoots its budget by at most one
// population. pagmo 2.18 gives cmaes, xnes, de, sade, de1220 and pso no batch-evaluator hook, so the
// evaluations inside a generation go one by one through Objective::Evaluate, in pagmo's own order:
// deterministic whatever the thread count.
//
// Only optimizers/pagmo_*.cc include this header (pagmo is a private dependency of the library).
#pragma once

#include <functional>
#include <string>
#include <utility>

#include <pagmo/algorithm.hpp>
#include <pagmo/types.hpp>

#include "optimizers/optimizer.h"

namespace pendubench {

// A pagmo UDP that evaluates through an Objective it does not own. pagmo copies UDPs, so it holds a
// pointer; every copy counts into the same Objective. Failed evaluations come back as
// Problem::kFailureFitness, never NaN, so pagmo's comparisons stay well defined.
class ObjectiveUdp {
 public:
  ObjectiveUdp() = default;  // pagmo requires a default-constructible UDP
  explicit ObjectiveUdp(Objective* objective) : objective_(objective) {}
  pagmo::vector_double fitness(const pagmo::vector_double& x) const;
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const;
  std::string get_name() const { return "pendubench objective"; }

 private:
  Objective* objective_ = nullptr;
};

// What the shared loop needs besides the algorithm.
struct PagmoRunSpec {
  std::string name;              // the registered name, for messages
  int population_size = 20;      // individuals evaluated per generation
  long max_generations = 0;      // 0: only the budget and the target stop the run
  long stall_generations = 0;    // stop (stalled) after this many generations without a better best; 0: never
};

// Builds the algorithm, one generation per evolve call, seeded with `seed`.
using PagmoAlgorithmMaker = std::function<pagmo::algorithm(unsigned seed)>;

// Runs the shared loop and finishes with FinishRun. Seeds: one std::mt19937_64 from run.seed gives
// the initial population (Uniform01 draws in the box), the algorithm's seed and the population's
// seed. pagmo exceptions become kBackendError with pagmo's message.
Result RunPagmo(Objective& objective, const RunContext& run, const PagmoRunSpec& spec,
                const PagmoAlgorithmMaker& make);

}  // namespace pendubench
