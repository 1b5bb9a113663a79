include(GoogleTest)

# Tests that read ../shared/data skip with a message when it is absent (a fresh clone).
set(GEOMOCAP_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Third-party evaluation data (optional)")

add_subdirectory(support)

# geomocap_test(<name> SOURCES ... LIBS ...): one GoogleTest executable, its tests registered
# one by one with ctest.
function(geomocap_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} geomocap_test_support GTest::gtest_main
    geomocap_warnings geomocap_sanitize)
  target_compile_definitions(${name} PRIVATE
    GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GEOMOCAP_SHARED_DIR="${GEOMOCAP_SHARED_DIR}"
    GEOMOCAP_CLI="$<TARGET_FILE:geomocap>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(label)
add_subdirectory(fusion)
add_subdirectory(media)
add_subdirectory(segment)
add_subdirectory(features)
add_subdirectory(rig)
add_subdirectory(ik)
add_subdirectory(synth)
add_subdirectory(eval)
add_subdirectory(pipeline)
add_subdirectory(cli)
add_subdirectory(exporters)
add_subdirectory(retarget)
add_subdirectory(capture)
add_subdirectory(check)
add_subdirectory(viewer)
add_subdirectory(live)
add_subdirectory(batch)
add_subdirectory(fuzz)
add_subdirectory(bad_inputs)
add_subdirectory(package)

# docs/ARCHITECTURE.md's module table against the code's includes (a few seconds, no build needed).
add_test(NAME architecture_includes COMMAND bash ${PROJECT_SOURCE_DIR}/tests/architecture/check_includes.sh ${PROJECT_SOURCE_DIR})
