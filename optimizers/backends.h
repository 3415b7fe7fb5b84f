// Each backend file defines one Register...() function that adds its optimizers to the registry.
// optimizer.cc calls them all once, on first use of the registry.
#pragma once

namespace pendubench {

void RegisterPaperPso();   // paper_pso.cc: the paper's PSO (eq. 18)
void RegisterPagmo();      // pagmo_algorithms.cc: pagmo's cmaes, xnes, de, sade, de1220, pso
void RegisterCeres();      // ceres_adapter.cc: ceres.lm, ceres.dogleg
void RegisterIpopt();      // ipopt_adapter.cc: ipopt.shooting, ipopt.multiple_shooting
void RegisterMeta();       // restarts.cc: restarts, hybrid
void RegisterNlopt();      // nlopt_adapter.cc: NLopt globals, locals and equality-constrained forms
void RegisterPortfolio();  // portfolio.cc: portfolio

}  // namespace pendubench
