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
  // The source the binary was built from (cmake/GitInfo.cmake, at build time): the commit ("unknown"
  // outside a git checkout), whether tracked files differed from it, and the SHA-256 of that
  // difference (`git diff HEAD`; empty when clean), so that two dirty builds are told apart.
  std::string git_commit;
  bool git_dirty = false;
  std::string git_diff_sha256;
};

const BuildInfo& GetBuildInfo();

}  // namespace pendubench
