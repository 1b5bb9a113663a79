# Fuzz targets: one LLVMFuzzerTestOneInput per reader (docs/ROBUSTNESS.md lists them).
#
# With GEOMOCAP_FUZZ=ON (clang, the "fuzz" preset, scripts/fuzz.sh) each links libFuzzer for the
# long coverage-guided runs. Otherwise each links fuzz_main.cc, a small replay-and-mutate
# driver, and ctest runs it on the seed corpora for a few seconds: a short fuzz run in the
# normal suite, and under ASan + UBSan in the sanitizer build. Inputs that once failed live in
# regressions/<target>/ and are replayed first.

set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(_data ${PROJECT_SOURCE_DIR}/tests/data)
set(_rigs ${PROJECT_SOURCE_DIR}/rigs)
set(_shared ${PROJECT_SOURCE_DIR}/../shared/data)
if(DEFINED GEOMOCAP_SHARED_DIR)
  set(_shared ${GEOMOCAP_SHARED_DIR}/data)
endif()

# geomocap_fuzz_target(<name> LIBS ... SEEDS <dirs or files> [SHARED <dirs under ../shared/data>]
#                      [DICT <file>] [MAX_LEN <bytes>])
function(geomocap_fuzz_target name)
  cmake_parse_arguments(ARG "" "DICT;MAX_LEN" "LIBS;SEEDS;SHARED" ${ARGN})
  set(target fuzz_${name})
  if(GEOMOCAP_FUZZ)
    add_executable(${target} fuzz_${name}.cc)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} fuzz_${name}.cc fuzz_main.cc)
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} geomocap_warnings geomocap_sanitize)
  target_compile_definitions(${target} PRIVATE GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

  # The corpora the runs start from, for scripts/fuzz.sh: committed seeds, then the regressions.
  set(corpora ${ARG_SEEDS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(PREPEND corpora ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  set(shared)
  foreach(dir ${ARG_SHARED})
    list(APPEND shared ${_shared}/${dir})
  endforeach()
  set(dict)
  if(ARG_DICT)
    set(dict ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT})
  endif()
  if(NOT ARG_MAX_LEN)
    set(ARG_MAX_LEN 4096)
  endif()
  set_property(GLOBAL APPEND PROPERTY GEOMOCAP_FUZZ_TARGETS ${name})
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${target}.corpora
       "corpora=${corpora}\nshared=${shared}\ndict=${dict}\nmax_len=${ARG_MAX_LEN}\n")

  if(NOT GEOMOCAP_FUZZ AND GEOMOCAP_BUILD_TESTS)
    set(args --runs 20000 --max-seconds 8 --max-len ${ARG_MAX_LEN})
    if(dict)
      list(APPEND args --dict ${dict})
    endif()
    # The shared data only where it is (a fresh clone has none): the driver skips a missing
    # corpus with a message.
    add_test(NAME ${target}_short COMMAND ${target} ${args} ${corpora} ${shared})
    set_tests_properties(${target}_short PROPERTIES TIMEOUT 240 LABELS fuzz)
  endif()
endfunction()

geomocap_fuzz_target(bvh LIBS geomocap::rig geomocap::export_bvh
  SEEDS ${_data}/bvh ${_corpus}/bvh SHARED mocap/edge-cases mocap/cmu DICT bvh.dict)
geomocap_fuzz_target(rig_json LIBS geomocap::rig
  SEEDS ${_rigs}/vitruvian.json ${_corpus}/rig_json DICT json.dict)
geomocap_fuzz_target(limits_json LIBS geomocap::rig geomocap::ik
  SEEDS ${_rigs}/limits DICT json.dict)
geomocap_fuzz_target(bone_map_json LIBS geomocap::rig
  SEEDS ${_rigs}/maps DICT json.dict)
geomocap_fuzz_target(profile_json LIBS geomocap::label
  SEEDS ${_rigs}/profiles DICT json.dict)
geomocap_fuzz_target(csv LIBS geomocap::eval geomocap::io geomocap::label
  SEEDS ${_corpus}/csv DICT csv.dict)
geomocap_fuzz_target(mask LIBS geomocap::pipeline
  SEEDS ${_corpus}/mask MAX_LEN 6200)
geomocap_fuzz_target(mask_image LIBS geomocap::media geomocap::pipeline
  SEEDS ${_corpus}/mask_image SHARED silhouettes/davis2016/hike/Annotations MAX_LEN 65536)
geomocap_fuzz_target(gltf LIBS geomocap::export_gltf geomocap::retarget geomocap::rig
  SEEDS ${_corpus}/gltf SHARED avatars/khronos/RiggedSimple avatars/khronos/RiggedFigure DICT gltf.dict
  MAX_LEN 65536)
