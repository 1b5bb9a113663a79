# The clip viewer (examples/viewer) and `geomocap view`. The committed viewer.bundle.js is what
# build.mjs makes from viewer.js and the pinned three.js (so it never goes stale); and in headless
# Chromium (viewer_test.mjs, through playwright-core) the page, served by `geomocap view` and
# opened as a file, plays clips the pipeline made, upright on the grid; server_test.mjs tries the
# server alone with hostile requests (files a .gltf does not name, links out, slow clients). scripts/setup.sh installs
# node, chromium and the npm packages; without them the tests skip (exit 77) saying so.

# The clips: track3d on the bundled masks, one camera, as GLB, BVH and a .gltf with its .bin.
set(VIEWER_CLIP_DIR ${CMAKE_CURRENT_BINARY_DIR}/clip)
file(MAKE_DIRECTORY ${VIEWER_CLIP_DIR})
add_test(NAME viewer_clip_make
  COMMAND $<TARGET_FILE:geomocap> track3d -q --front ${PROJECT_SOURCE_DIR}/examples/sample_masks/masks
    --out ${VIEWER_CLIP_DIR}/points.csv --bvh ${VIEWER_CLIP_DIR}/clip.bvh --glb ${VIEWER_CLIP_DIR}/clip.glb --fps 8)
add_test(NAME viewer_clip_make_gltf
  COMMAND $<TARGET_FILE:geomocap> track3d -q --front ${PROJECT_SOURCE_DIR}/examples/sample_masks/masks
    --out ${VIEWER_CLIP_DIR}/points_split.csv --glb ${VIEWER_CLIP_DIR}/clip_split.gltf --fps 8)
set_tests_properties(viewer_clip_make viewer_clip_make_gltf PROPERTIES FIXTURES_SETUP viewer_clip)

find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME viewer_bundle_current COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/viewer/build.mjs --check)
  # The page in a browser: in the Release suite only. What it tests is the page's JavaScript;
  # the C++ under it (view's server) runs under the sanitizers in viewer_server below, and the
  # browser test costs 40 s or more of CI for each suite.
  if(NOT GEOMOCAP_SANITIZE)
    add_test(NAME viewer_chromium
      COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/viewer/viewer_test.mjs
        --geomocap $<TARGET_FILE:geomocap> --clips ${VIEWER_CLIP_DIR})
    set_tests_properties(viewer_chromium PROPERTIES FIXTURES_REQUIRED viewer_clip SKIP_RETURN_CODE 77 TIMEOUT 120)
  endif()
  # The server alone, no browser: path confinement of a .gltf's files, slow clients.
  add_test(NAME viewer_server
    COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/viewer/server_test.mjs
      --geomocap $<TARGET_FILE:geomocap> --clips ${VIEWER_CLIP_DIR})
  set_tests_properties(viewer_server PROPERTIES FIXTURES_REQUIRED viewer_clip TIMEOUT 60)
  set_tests_properties(viewer_bundle_current PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
else()
  message(STATUS "node not found: the viewer's bundle and browser tests are not registered (scripts/setup.sh installs it)")
endif()
