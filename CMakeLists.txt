cmake_minimum_required(VERSION 3.25)
project(geomocap VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Markerless motion capture from silhouettes to animated skeletons")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GEOMOCAP_BUILD_TESTS "Build the test suite" ON)
option(GEOMOCAP_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(GEOMOCAP_BUILD_EXAMPLES "Build the example programs" ON)
option(GEOMOCAP_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Meant for CI's Release build, once that build is warning-free with geomocap_warnings' flags:
# geomocap's own targets only, never a consumer's.
option(GEOMOCAP_WERROR "Treat compiler warnings in geomocap's own targets as errors" OFF)
option(GEOMOCAP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see the fuzz preset)" OFF)
option(GEOMOCAP_LONG_TESTS "Register the long-input check of tests/pipeline (an hour of video, ctest -L long)" OFF)

# Public dependencies: Debian packages only (scripts/setup.sh installs them).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(assimp REQUIRED)
# Debian's assimp exports draco as a link dependency of its users, so every program that links
# assimp names libdraco itself, ahead of libtinygltf; libdraco carries tinygltf symbols of
# another version, and the dynamic linker then binds our glTF reading to them ("FS callback not
# set"). libassimp.so loads libdraco on its own, after the program's own libraries.
get_target_property(_assimp_links assimp::assimp INTERFACE_LINK_LIBRARIES)
if(_assimp_links)
  list(FILTER _assimp_links EXCLUDE REGEX "draco")
  set_target_properties(assimp::assimp PROPERTIES INTERFACE_LINK_LIBRARIES "${_assimp_links}")
endif()
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# The command line's own infrastructure (src/cli): xxHash for batch capture's resume stamps,
# cpp-httplib for `geomocap view`'s server. Debian ships pkg-config files for both.
find_package(PkgConfig REQUIRED)
pkg_check_modules(xxhash REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(httplib REQUIRED IMPORTED_TARGET cpp-httplib)
# `geomocap live`: liblo for --vmc (OSC over UDP), Boost.Beast (header-only) for its server.
pkg_check_modules(liblo REQUIRED IMPORTED_TARGET liblo)
find_package(Boost 1.74 REQUIRED)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/GeomocapTargets.cmake)

add_subdirectory(src)
add_subdirectory(exporters)

if(GEOMOCAP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEOMOCAP_FUZZ AND NOT GEOMOCAP_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
if(GEOMOCAP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(GEOMOCAP_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# Install: the module libraries as geomocap:: targets with geomocapConfig.cmake, the public
# headers, rigs/ (to share/geomocap/rigs) and the CLI (src/cli). Tests, benchmarks and examples
# are never installed; tests/package checks the result from an outside project.
geomocap_install()
