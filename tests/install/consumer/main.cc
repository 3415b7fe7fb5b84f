// Solves a case through the installed libraries: the registry, the run contract and the reference;
// and writes that run as the run record's row (the experiments library's public API).
#include <iostream>

#include "core/case.h"
#include "core/objective.h"
#include "core/problem.h"
#include "experiments/record/run_record.h"
#include "experiments/suite/runner.h"
#include "optimizers/optimizer.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const pendubench::Case c = pendubench::LoadCase(argv[1]);
  const pendubench::SteeringProblem problem(c);
  pendubench::Objective objective(problem, pendubench::Budget{20000, 0, problem.eps0()});
  pendubench::RunContext run;
  run.seed = 1;
  const pendubench::Result r = pendubench::MakeOptimizer("ipopt.shooting", {})->Run(objective, run);
  std::cout << pendubench::ToString(r.status) << " " << r.verified.ft << "\n";
  const pendubench::RunRecordColumns record({&c});
  pendubench::RunFacts facts;
  facts.problem_case = &c;
  facts.result = &r;
  std::cout << record.HeaderLine() << "\n" << record.Row(facts);
  return r.success ? 0 : 1;
}
