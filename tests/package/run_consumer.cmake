# Driver of the tests/package ctests (cmake -P; every -D comes from tests/package/CMakeLists.txt).
#   MODE=install       install BUILD_DIR into a fresh PREFIX and check the installed layout
#   MODE=find_package  build and run consumer/ against PREFIX; run the installed CLI; check that
#                      incompatible versions are refused (version/)
#   MODE=headers       compile every public header alone, from PREFIX (headers/)
cmake_minimum_required(VERSION 3.25)

function(fail)
  string(JOIN "" text ${ARGN})
  message(FATAL_ERROR "package test (${MODE}): ${text}")
endfunction()

# run(<what> <command...>): runs it, fails with its output unless it exits 0; output in RUN_OUTPUT.
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    fail("${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(RUN_OUTPUT "${out}${err}" PARENT_SCOPE)
endfunction()

# configure(<source> <binary> [-D...]): a fresh configure of an outside project against PREFIX
# only (no user package registry, so the build tree can never be found instead).
set(_consumer_flags)
if(SANITIZE)
  # The installed static libraries were compiled with ASan/UBSan; their consumer must link
  # the runtimes (geomocap_SANITIZE in the config says so).
  set(_consumer_flags
    "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined -fno-omit-frame-pointer"
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()
macro(configure_command var source binary)
  set(${var} ${CMAKE_COMMAND} -S ${source} -B ${binary} -G ${GENERATOR}
    -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_PREFIX_PATH=${PREFIX}
    -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    ${_consumer_flags} ${ARGN})
endmacro()

include(${MANIFEST})

if(MODE STREQUAL "install")
  file(REMOVE_RECURSE ${PREFIX})
  run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX})

  # One static library per module, and the package files.
  foreach(module IN LISTS MODULES)
    file(GLOB lib ${PREFIX}/lib*/lib${module}.a)
    if(NOT lib)
      fail("lib${module}.a not installed under ${PREFIX}/lib*")
    endif()
  endforeach()
  file(GLOB config_dir ${PREFIX}/lib*/cmake/geomocap)
  foreach(file geomocapConfig.cmake geomocapConfigVersion.cmake geomocapTargets.cmake)
    if(NOT EXISTS ${config_dir}/${file})
      fail("${file} not installed in ${PREFIX}/lib*/cmake/geomocap")
    endif()
  endforeach()
  if(NOT EXISTS ${PREFIX}/bin/geomocap)
    fail("the CLI is not installed as ${PREFIX}/bin/geomocap")
  endif()

  # The public headers, all of them and nothing else (src/ and exporters/ keep the private ones).
  file(GLOB_RECURSE source_headers RELATIVE ${SOURCE_DIR}/include ${SOURCE_DIR}/include/*)
  file(GLOB_RECURSE installed_headers RELATIVE ${PREFIX}/include ${PREFIX}/include/*)
  list(SORT source_headers)
  list(SORT installed_headers)
  if(NOT source_headers STREQUAL installed_headers)
    fail("installed headers differ from include/:\n  source: ${source_headers}\n  installed: ${installed_headers}")
  endif()
  list(LENGTH installed_headers n)
  if(NOT n EQUAL NUM_HEADERS)
    fail("${n} headers installed, ${NUM_HEADERS} at configure time (reconfigure?)")
  endif()
  # A public header may include only public headers and outside libraries.
  foreach(header IN LISTS installed_headers)
    file(STRINGS ${PREFIX}/include/${header} includes REGEX "^#include \"")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" included "${line}")
      if(NOT EXISTS ${PREFIX}/include/${included})
        fail("${header} includes \"${included}\", which is not a public header")
      endif()
    endforeach()
  endforeach()

  # rigs/ as in the source tree.
  file(GLOB_RECURSE source_rigs RELATIVE ${SOURCE_DIR}/rigs ${SOURCE_DIR}/rigs/*)
  file(GLOB_RECURSE installed_rigs RELATIVE ${PREFIX}/share/geomocap/rigs ${PREFIX}/share/geomocap/rigs/*)
  list(SORT source_rigs)
  list(SORT installed_rigs)
  if(NOT source_rigs OR NOT source_rigs STREQUAL installed_rigs)
    fail("installed rigs differ from rigs/:\n  source: ${source_rigs}\n  installed: ${installed_rigs}")
  endif()

  # Nothing internal leaks into the exported targets: no flag targets, no build or source paths.
  file(GLOB target_files ${config_dir}/geomocapTargets*.cmake)
  foreach(file IN LISTS target_files)
    file(READ ${file} text)
    foreach(leak geomocap_warnings geomocap_sanitize "${SOURCE_DIR}/" "${BUILD_DIR}/")
      string(FIND "${text}" "${leak}" at)
      if(NOT at EQUAL -1)
        fail("${file} names ${leak}")
      endif()
    endforeach()
  endforeach()
  message(STATUS "installed ${n} headers, the libraries of ${MODULES}, the CLI and rigs/ into ${PREFIX}")

elseif(MODE STREQUAL "find_package")
  set(work ${WORK_DIR}/find_package)
  file(REMOVE_RECURSE ${work})
  file(MAKE_DIRECTORY ${work})

  # The installed CLI runs and knows its version.
  run("geomocap --version" ${PREFIX}/bin/geomocap --version)
  string(FIND "${RUN_OUTPUT}" "geomocap ${VERSION}" at)
  if(at EQUAL -1)
    fail("geomocap --version printed '${RUN_OUTPUT}', not 'geomocap ${VERSION}'")
  endif()
  run("geomocap --help" ${PREFIX}/bin/geomocap --help)
  if(NOT RUN_OUTPUT MATCHES "capture")
    fail("geomocap --help does not list the capture command:\n${RUN_OUTPUT}")
  endif()

  configure_command(cmd ${SOURCE_DIR}/tests/package/consumer ${work}/build)
  run("configuring the consumer" ${cmd})
  # Found in the prefix, not anywhere else.
  file(STRINGS ${work}/build/CMakeCache.txt found REGEX "^geomocap_DIR:")
  string(REGEX REPLACE "^[^=]*=" "" found "${found}")
  string(FIND "${found}" "${PREFIX}/" at)
  if(NOT at EQUAL 0)
    fail("the consumer found geomocap in '${found}', not under ${PREFIX}")
  endif()
  run("building the consumer" ${CMAKE_COMMAND} --build ${work}/build -j2)
  run("running the consumer" ${work}/build/consumer ${work})
  message(STATUS "${RUN_OUTPUT}")
  string(FIND "${RUN_OUTPUT}" "consumer: rigs ${PREFIX}/share/geomocap/rigs" at)
  if(at EQUAL -1)
    fail("the consumer did not read the installed rigs/:\n${RUN_OUTPUT}")
  endif()

  # Incompatible versions are refused by the version file (SameMinorVersion: 0.2 and 9.0 both),
  # with the installed config found and named as the reason.
  foreach(request 9.0 0.2)
    configure_command(cmd ${SOURCE_DIR}/tests/package/version ${work}/version-${request}
      -DREQUESTED_VERSION=${request})
    execute_process(COMMAND ${cmd} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(rc EQUAL 0)
      fail("find_package(geomocap ${request}) succeeded against ${VERSION}:\n${out}")
    endif()
    if(NOT err MATCHES "version: ${VERSION}")
      fail("find_package(geomocap ${request}) failed, but not for the version:\n${err}")
    endif()
  endforeach()

elseif(MODE STREQUAL "headers")
  set(work ${WORK_DIR}/headers)
  file(REMOVE_RECURSE ${work})
  configure_command(cmd ${SOURCE_DIR}/tests/package/headers ${work}
    -DHEADER_SOURCES_DIR=${HEADER_SOURCES_DIR} -DEXPECTED_HEADERS=${NUM_HEADERS})
  run("configuring the header check" ${cmd})
  set(keep_going)
  if(GENERATOR STREQUAL "Ninja")
    set(keep_going -- -k 0)  # report every header that does not compile, not only the first
  endif()
  run("compiling every public header alone" ${CMAKE_COMMAND} --build ${work} -j2 ${keep_going})
  message(STATUS "${NUM_HEADERS} public headers compile on their own")

else()
  fail("unknown MODE '${MODE}'")
endif()
