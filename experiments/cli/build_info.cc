#include "experiments/cli/build_info.h"

#include <Eigen/Core>
#include <ceres/version.h>
#include <nlohmann/json.hpp>
#include <sstream>

namespace pendubench {

const BuildInfo& GetBuildInfo() {
  static const BuildInfo info = [] {
    BuildInfo b;
    b.version = PENDUBENCH_VERSION;
    b.compiler = PENDUBENCH_COMPILER;
    b.flags = PENDUBENCH_CXX_FLAGS;
    b.build_type = PENDUBENCH_BUILD_TYPE;
    std::ostringstream libs;
    libs << "Ceres " << CERES_VERSION_STRING << ", Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION
         << "." << EIGEN_MINOR_VERSION << ", nlohmann_json " << NLOHMANN_JSON_VERSION_MAJOR << "."
         << NLOHMANN_JSON_VERSION_MINOR << "." << NLOHMANN_JSON_VERSION_PATCH << ", " << PENDUBENCH_LIBRARY_VERSIONS;
    b.libraries = libs.str();
    return b;
  }();
  return info;
}

}  // namespace pendubench
