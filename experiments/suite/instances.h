// A suite's instances in the open: each one resolved to the numbers that define it (start, target,
// model), with a hash of those numbers, for manifest.json, `pendubench instances` and the commands
// that take a suite file with `--instance NAME#K` in place of a case file.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/case.h"
#include "experiments/suite/suite.h"

namespace pendubench {

// The resolved numbers of an instance as text, one "key=values" line each, every number in its
// round-trip decimal form (FormatNumber), values comma-separated, mu's rows separated by ';':
//   links=2 / passive=2 / mu=a1,a3;a3,a2 / length_m=l1,l2 / start_q=... / start_dq=... / target_q=...
// Two instances with the same text define the same steering problem's model, start and target.
std::string ResolvedText(const Case& c);
// SHA-256 of ResolvedText, 64 lowercase hex digits.
std::string ResolvedSha256(const Case& c);

// {name, group, family, instance, links, passive, mu, length_m, start_q, start_dq, target_q, sha256}.
nlohmann::json InstanceJson(const SuiteInstance& inst);
// Every instance of the suite in its order.
nlohmann::json InstancesJson(const Suite& suite);

// The instance named `name` (e.g. "targets#7" or a listed case's name). Throws
// std::invalid_argument naming the suite file and the names it has.
const SuiteInstance& FindInstance(const Suite& suite, const std::string& name);

// The case a command runs: the case file `file`, or, when `instance` is not empty, that instance of
// the suite file `file`. Throws std::invalid_argument (a case or suite error, or no such instance).
Case LoadCaseOrInstance(const std::string& file, const std::string& instance);

}  // namespace pendubench
