// What built this binary: for `--version` and for manifest.json.
#pragma once

#include <string>

namespace pendubench {

struct BuildInfo {
  std::string version;     // project version
  std::string compiler;    // e.g. "GNU 12.2.0"
  std::string flags;       // CMAKE_CXX_FLAGS of the build type
  std::string build_type;  // Release, Debug
  std::string libraries;   // "Ceres 2.1.0, SUNDIALS 6.4.1, ..."
};

const BuildInfo& GetBuildInfo();

}  // namespace pendubench
