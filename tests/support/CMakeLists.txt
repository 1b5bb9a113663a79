add_library(geomocap_test_support STATIC shapes.cc test_paths.cc)
target_include_directories(geomocap_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(geomocap_test_support
  PUBLIC geomocap::core opencv_core GTest::gtest
  PRIVATE opencv_imgproc geomocap_warnings geomocap_sanitize)
target_compile_definitions(geomocap_test_support PRIVATE
  GEOMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GEOMOCAP_SHARED_DIR="${GEOMOCAP_SHARED_DIR}")
