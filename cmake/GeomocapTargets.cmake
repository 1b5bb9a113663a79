# Warnings and sanitizer flags live on INTERFACE targets, never in global flags, so that
# consumers of the installed package do not inherit them.
add_library(geomocap_warnings INTERFACE)
target_compile_options(geomocap_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wconversion -Wsign-conversion
    -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough>
  # GCC 12 reports -Wrestrict falsely inside std::string concatenation (GCC bug 105329).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(GEOMOCAP_WERROR)
  target_compile_options(geomocap_warnings INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-Werror>)
endif()

add_library(geomocap_sanitize INTERFACE)
if(GEOMOCAP_SANITIZE)
  # -g1 (line tables only), last on the command line so it wins over RelWithDebInfo's -g:
  # sanitizer reports keep file:line for every frame, and the build compiles about a quarter
  # faster and links far smaller objects than with full debug information.
  target_compile_options(geomocap_sanitize INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  target_link_options(geomocap_sanitize INTERFACE -fsanitize=address,undefined)
endif()

# geomocap_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One library per module: geomocap_<name>, alias geomocap::<name>, headers under
# include/geomocap/<name>/.
function(geomocap_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(geomocap_${name} ${ARG_SOURCES})
  add_library(geomocap::${name} ALIAS geomocap_${name})
  target_include_directories(geomocap_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  # The flag targets are wrapped in $<BUILD_INTERFACE:>: a static library exports its private
  # links as $<LINK_ONLY:...>, and these two would otherwise have to be installed and would
  # reach consumers. A sanitized install still needs its consumers to link with
  # -fsanitize=address,undefined themselves (geomocap_SANITIZE in the package config says so).
  target_link_libraries(geomocap_${name}
    PUBLIC ${ARG_PUBLIC_DEPS}
    PRIVATE ${ARG_PRIVATE_DEPS} $<BUILD_INTERFACE:geomocap_warnings> $<BUILD_INTERFACE:geomocap_sanitize>)
  target_compile_features(geomocap_${name} PUBLIC cxx_std_20)
  set_target_properties(geomocap_${name} PROPERTIES EXPORT_NAME ${name})
  set_property(GLOBAL APPEND PROPERTY GEOMOCAP_MODULES geomocap_${name})
endfunction()

# geomocap_install(): after every module is defined (top-level CMakeLists.txt, install section).
# Installs each module's static library into the export set geomocapTargets (namespace
# geomocap::), an umbrella geomocap::geomocap that links them all, include/geomocap/**, rigs/,
# and geomocapConfig.cmake with its version file. The CLI installs itself (src/cli).
function(geomocap_install)
  get_property(modules GLOBAL PROPERTY GEOMOCAP_MODULES)
  add_library(geomocap_geomocap INTERFACE)
  add_library(geomocap::geomocap ALIAS geomocap_geomocap)
  target_link_libraries(geomocap_geomocap INTERFACE ${modules})
  set_target_properties(geomocap_geomocap PROPERTIES EXPORT_NAME geomocap)

  install(TARGETS ${modules} geomocap_geomocap EXPORT geomocapTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # Public headers only: private ones live next to the sources in src/ and exporters/.
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/geomocap
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/rigs/
    DESTINATION ${CMAKE_INSTALL_DATADIR}/geomocap/rigs)

  set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/geomocap)
  install(EXPORT geomocapTargets NAMESPACE geomocap:: DESTINATION ${config_dir})
  # Read by geomocapConfig.cmake.in: installed-relative paths (PATH_VARS) and the flags a
  # consumer has to match.
  set(GEOMOCAP_INSTALL_RIGS_DIR ${CMAKE_INSTALL_DATADIR}/geomocap/rigs)
  set(GEOMOCAP_INSTALL_INCLUDE_DIR ${CMAKE_INSTALL_INCLUDEDIR})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/geomocapConfig.cmake.in
    ${PROJECT_BINARY_DIR}/geomocapConfig.cmake
    INSTALL_DESTINATION ${config_dir}
    PATH_VARS GEOMOCAP_INSTALL_RIGS_DIR GEOMOCAP_INSTALL_INCLUDE_DIR)
  # SameMinorVersion: before 1.0 every minor release may break the API (the usual 0.x
  # convention), so find_package(geomocap 0.1) must accept 0.1.x but not 0.2; SameMajorVersion
  # would let a 0.1 consumer pick up an incompatible 0.2. Switch to SameMajorVersion at 1.0.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/geomocapConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/geomocapConfig.cmake ${PROJECT_BINARY_DIR}/geomocapConfigVersion.cmake
    DESTINATION ${config_dir})
endfunction()
