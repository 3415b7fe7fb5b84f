// manifest.json of a run folder: what ran (the suite and case files by hash, every instance
// resolved, the variants, the run record's schema), by which build, how; and the checks --resume
// makes against it before it keeps a single row.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "experiments/suite/runner.h"
#include "experiments/suite/suite.h"

namespace pendubench {

// The variants as the manifest lists them (label, optimizer, options, seed_independent, repetitions).
nlohmann::json VariantsJson(const Suite& suite);
// What built this binary; --resume compares it with the manifest's.
nlohmann::json BuildJson();
// A new sweep's manifest (end_time null until it ends).
nlohmann::json Manifest(const Suite& suite, const RunnerOptions& o, const std::string& start, int total_runs);
// Throws std::invalid_argument ("--resume: PATH ...") unless the manifest at manifest_path was written
// for this suite file, its case files, variants and resolved instances, by this build, for this shard.
void CheckResumable(const nlohmann::json& manifest, const std::string& manifest_path, const Suite& suite,
                    const RunnerOptions& o);

}  // namespace pendubench
