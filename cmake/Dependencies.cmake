# Dependency discovery for Debian 12's packages. Each dependency becomes one imported target named
# pendubench::<name>, so the rest of the build never sees the packaging quirks. Also installed with
# the CMake package (cmake/Install.cmake), where a consumer's find_package(pendubench) runs it.
if(TARGET pendubench::sundials)
  return()  # already found in this project
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Eigen as Debian's libpagmo was compiled with it (baseline x86-64: 16-byte alignment, glibc malloc
# taken as aligned), in every build: Eigen storage that libpagmo allocates is freed by destructors
# inlined into our code (pagmo::cmaes, pagmo::xnes), so both sides must pick the same allocator.
# Eigen would otherwise switch to its handmade aligned allocator under AddressSanitizer or AVX
# (-march=native), and free() would meet a pointer it did not return.
set_property(TARGET Eigen3::Eigen APPEND PROPERTY
  INTERFACE_COMPILE_DEFINITIONS EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1)
find_package(Ceres 2.1 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 QUIET)            # header-only; Debian's package may ship no config
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(Pagmo 2.18 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Odeint: the reference's Runge-Kutta engine
find_package(PkgConfig REQUIRED)

# NLopt: Debian ships two configs, one for the C library (target NLopt::nlopt) and one for the C++
# wrapper (NLopt::nlopt_cxx). We use the C++ API; take whichever target the found config defines.
find_package(NLopt QUIET CONFIG PATHS /usr/lib/x86_64-linux-gnu/cmake/nlopt_cxx NO_DEFAULT_PATH)
if(NOT TARGET NLopt::nlopt_cxx AND NOT TARGET NLopt::nlopt)
  find_package(NLopt REQUIRED CONFIG)
endif()
add_library(pendubench::nlopt INTERFACE IMPORTED)
if(TARGET NLopt::nlopt_cxx)
  target_link_libraries(pendubench::nlopt INTERFACE NLopt::nlopt_cxx)
else()
  target_link_libraries(pendubench::nlopt INTERFACE NLopt::nlopt)
endif()

# Ipopt 3.11 has only pkg-config; its headers sit under coin/ and need HAVE_CSTDDEF (the .pc sets it).
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
add_library(pendubench::ipopt INTERFACE IMPORTED)
target_link_libraries(pendubench::ipopt INTERFACE PkgConfig::IPOPT)

# SUNDIALS 6.4: link the four libraries directly (Debian's SUNDIALSConfig drags in Trilinos and MPI
# targets we do not need).
find_path(SUNDIALS_INCLUDE_DIR cvodes/cvodes.h REQUIRED)
file(STRINGS ${SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h SUNDIALS_VERSION_LINE REGEX "define SUNDIALS_VERSION ")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" SUNDIALS_VERSION "${SUNDIALS_VERSION_LINE}")
foreach(lib cvodes nvecserial sunmatrixdense sunlinsoldense)
  find_library(SUNDIALS_${lib}_LIBRARY sundials_${lib} REQUIRED)
  list(APPEND SUNDIALS_LIBRARIES ${SUNDIALS_${lib}_LIBRARY})
endforeach()
add_library(pendubench::sundials INTERFACE IMPORTED)
target_include_directories(pendubench::sundials INTERFACE ${SUNDIALS_INCLUDE_DIR})
target_link_libraries(pendubench::sundials INTERFACE ${SUNDIALS_LIBRARIES})

add_library(pendubench::cli11 INTERFACE IMPORTED)
if(TARGET CLI11::CLI11)
  target_link_libraries(pendubench::cli11 INTERFACE CLI11::CLI11)
endif()
