// Each backend file defines one Register...() function that adds its optimizers to the registry.
// registry.cc calls them all once, on first use of the registry.
#pragma once

namespace pendubench {

void RegisterPaperPso();     // paper_pso.cc: the paper's PSO (eq. 18)
void RegisterNlopt();        // nlopt_adapter.cc: NLopt globals, locals and equality-constrained forms

}  // namespace pendubench
