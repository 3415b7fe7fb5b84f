// The run list of a suite: instances x variants x repetitions, in that order (variants added after
// loading follow in a second such block; a seed-independent variant runs once per instance), each
// run's seed, the shards of a cluster's job array, and the run record's columns for the suite.
//
// Reproducible by construction: run i's seed is HashStrings({suite, case, instance, label,
// repetition}) (FNV-1a 64 + SplitMix64 finaliser), a pure function of names.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "experiments/record/run_record.h"
#include "experiments/suite/suite.h"

namespace pendubench {

struct RunSpec {
  int index = 0;     // in the full run list
  int instance = 0;  // into Suite::instances
  int variant = 0;   // into Suite::variants
  int repetition = 0;
  uint64_t seed = 0;
};

uint64_t RunSeed(const std::string& suite, const std::string& case_name, int instance, const std::string& label,
                 int repetition);
std::vector<RunSpec> MakeRunList(const Suite& suite);

// --shard K/N (1 <= K <= N): the runs with index % N == K - 1.
struct Shard {
  int k = 1, n = 1;
  bool Takes(int index) const { return index % n == k - 1; }
  std::string ToString() const { return std::to_string(k) + "/" + std::to_string(n); }
};
Shard ParseShard(const std::string& text);  // throws std::invalid_argument

// The identity columns of run `spec`'s row, and the columns of the suite's runs.csv.
RunIdentity IdentityOf(const Suite& suite, const RunSpec& spec);
RunRecordColumns RecordColumnsOf(const Suite& suite);

}  // namespace pendubench
