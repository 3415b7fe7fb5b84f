// Solves a case through the installed libraries: the registry, the run contract and the reference.
#include <iostream>

#include "core/case.h"
#include "core/objective.h"
#include "core/problem.h"
#include "optimizers/optimizer.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const pendubench::SteeringProblem problem(pendubench::LoadCase(argv[1]));
  pendubench::Objective objective(problem, pendubench::Budget{20000, 0, problem.eps0()});
  pendubench::RunContext run;
  run.seed = 1;
  const pendubench::Result r = pendubench::MakeOptimizer("ipopt.shooting", {})->Run(objective, run);
  std::cout << pendubench::ToString(r.status) << " " << r.verified.ft << "\n";
  return r.success ? 0 : 1;
}
