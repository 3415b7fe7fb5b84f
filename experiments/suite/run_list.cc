#include "experiments/suite/run_list.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "core/random.h"

namespace pendubench {

uint64_t RunSeed(const std::string& suite, const std::string& case_name, int instance, const std::string& label,
                 int repetition) {
  return HashStrings({suite, case_name, std::to_string(instance), label, std::to_string(repetition)});
}

std::vector<RunSpec> MakeRunList(const Suite& suite) {
  std::vector<RunSpec> runs;
  const size_t file_variants = std::min<size_t>(std::max(0, suite.file_variants), suite.variants.size());
  for (auto [first, last] : {std::pair<size_t, size_t>{0, file_variants}, {file_variants, suite.variants.size()}})
    for (size_t i = 0; i < suite.instances.size(); ++i)
      for (size_t v = first; v < last; ++v) {
        if (!suite.variants[v].RunsOn(suite.instances[i])) continue;
        for (int r = 0; r < suite.RepetitionsOf(suite.variants[v], suite.instances[i]); ++r) {
          RunSpec s;
          s.index = static_cast<int>(runs.size());
          s.instance = static_cast<int>(i);
          s.variant = static_cast<int>(v);
          s.repetition = r;
          s.seed = suite.numbered_seeds ? static_cast<uint64_t>(r + 1)
                                        : RunSeed(suite.name, suite.instances[i].family, suite.instances[i].instance,
                                                  suite.variants[v].label, r);
          runs.push_back(s);
        }
      }
  return runs;
}

Shard ParseShard(const std::string& text) {
  Shard s;
  int k = 0, n = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &k, &n, &extra) != 2 || n < 1 || k < 1 || k > n)
    throw std::invalid_argument("--shard '" + text + "': expected K/N with 1 <= K <= N (e.g. 3/10)");
  s.k = k;
  s.n = n;
  return s;
}

RunIdentity IdentityOf(const Suite& suite, const RunSpec& spec) {
  const SuiteInstance& inst = suite.instances[spec.instance];
  const OptimizerVariant& var = suite.variants[spec.variant];
  return {spec.index, suite.name,    inst.group,      inst.family, inst.instance,
          var.label,  var.optimizer, spec.repetition, spec.seed};
}

RunRecordColumns RecordColumnsOf(const Suite& suite) {
  std::vector<const Case*> cases;
  for (const SuiteInstance& s : suite.instances) cases.push_back(&s.problem_case);
  return RunRecordColumns(cases);
}

}  // namespace pendubench
