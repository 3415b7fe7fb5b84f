#include "experiments/io/theta_input.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/format.h"

namespace pendubench {

std::vector<double> ReadSolutionTheta(const std::string& path, const ControllerLayout& layout) {
  return ParseSolutionTheta(ParseTomlFile(path, "solution"), path, layout);
}

std::vector<double> ParseSolutionTheta(const toml::table& table, const std::string& source,
                                       const ControllerLayout& layout) {
  const TomlView root(table, "", source);
  const TomlView th = root.RequiredTable("theta", "the parameter values by name");
  std::vector<std::string> names;
  for (const ParameterSpec& p : layout.parameters()) names.push_back(p.name);
  th.AllowOnly(names);
  std::vector<double> full;
  for (const ParameterSpec& p : layout.parameters()) {
    if (!th.Has(p.name)) {
      if (p.free) th.Fail(p.name, "missing; required: a number (a free parameter)");
      full.push_back(p.value);
      continue;
    }
    const double v = th.Number(p.name, NumberRule::Finite());
    if (p.free && !(v >= p.lower && v <= p.upper))
      th.Fail(p.name, "must lie in its bounds [" + FormatNumber(p.lower) + ", " + FormatNumber(p.upper) + "], got " +
                          FormatNumber(v));
    full.push_back(v);
  }
  try {
    return layout.ThetaFromFull(full);
  } catch (const std::invalid_argument& e) {
    th.FailAt("theta", e.what());
  }
}

std::vector<double> ParseThetaList(const std::string& text, const ControllerLayout& layout, const std::string& flag) {
  std::vector<double> theta;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (used == 0 || used != item.size() || !std::isfinite(v))
      throw std::invalid_argument(flag + ": '" + item + "' is not a finite number");
    theta.push_back(v);
  }
  if (static_cast<int>(theta.size()) != layout.num_free()) {
    const std::string names = Join(layout.free_names(), ",");
    throw std::invalid_argument(flag + ": expected " + std::to_string(layout.num_free()) + " values (" + names +
                                "), got " + std::to_string(theta.size()));
  }
  return theta;
}

void CheckThetaInBounds(std::span<const double> theta, const ControllerLayout& layout, const std::string& flag) {
  const Bounds b = layout.bounds();
  const std::vector<std::string> names = layout.free_names();
  for (size_t k = 0; k < theta.size() && k < names.size(); ++k)
    if (!(theta[k] >= b.lower[k] && theta[k] <= b.upper[k]))
      throw std::invalid_argument(flag + ": " + names[k] + " must lie in its bounds [" + FormatNumber(b.lower[k]) +
                                  ", " + FormatNumber(b.upper[k]) + "], got " + FormatNumber(theta[k]));
}

}  // namespace pendubench
