add_executable(geomocap main.cc cmd_features.cc interrupt.cc)
target_compile_definitions(geomocap PRIVATE GEOMOCAP_VERSION="${PROJECT_VERSION}")
target_link_libraries(geomocap PRIVATE
  geomocap::features geomocap::io geomocap::media CLI11::CLI11 opencv_imgproc
  geomocap_warnings geomocap_sanitize)
