# Live capture: the paced source and the stream's messages (a library module, no networking),
# and the network outputs `geomocap live` uses (the WebSocket server, Boost.Beast; the VMC
# sender, liblo), a static library of the command line's, not installed.
geomocap_module(live
  SOURCES paced_source.cc pose_message.cc
  PUBLIC_DEPS geomocap::core geomocap::media geomocap::rig geomocap::label opencv_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgproc)

find_package(Threads REQUIRED)
add_library(geomocap_live_net STATIC ws_server.cc vmc_sender.cc)
target_include_directories(geomocap_live_net PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(geomocap_live_net
  PUBLIC geomocap::live geomocap::core geomocap::rig
  PRIVATE Boost::headers PkgConfig::liblo nlohmann_json::nlohmann_json Threads::Threads geomocap_warnings geomocap_sanitize)
