#include "optimizers/inner.h"

namespace pendubench {

OptionMap TakePrefixed(OptionMap* values, const std::string& role) {
  OptionMap inner;
  const std::string prefix = role + ".";
  for (auto it = values->begin(); it != values->end();) {
    if (it->first.size() > prefix.size() && it->first.compare(0, prefix.size(), prefix) == 0) {
      inner[it->first.substr(prefix.size())] = it->second;
      it = values->erase(it);
    } else {
      ++it;
    }
  }
  return inner;
}

std::unique_ptr<Optimizer> MakeInner(const std::string& who, const std::string& role, const std::string& name,
                                     const OptionMap& options, bool must_be_local) {
  const OptimizerInfo* info = nullptr;
  try {
    info = &FindOptimizer(name);
  } catch (const OptionError& e) {
    throw OptionError(who + ": option '" + role + "': " + e.what());
  }
  Require(info->family != "meta", who, role, "must name a backend, not another meta-optimizer ('" + name + "')");
  if (must_be_local)
    Require(info->local, who, role, "must name a local method (one that starts from a point); '" + name + "' is not");
  try {
    return MakeOptimizer(name, options);
  } catch (const OptionError& e) {
    throw OptionError(who + ": options '" + role + ".*' for " + name + ": " + e.what());
  }
}

std::vector<double> UniformPoint(std::mt19937_64& rng, const Bounds& box) {
  std::vector<double> x(box.lower.size());
  for (size_t j = 0; j < x.size(); ++j) x[j] = box.lower[j] + Uniform01(rng()) * (box.upper[j] - box.lower[j]);
  return x;
}

}  // namespace pendubench
