# geomocap live: the live module (paced source, messages), the WebSocket server with real
# sockets, the VMC sender against an OSC listener, and the command end to end on the capture
# sequence (tests/capture) played at its rate: the stream, VMC, the recording, Ctrl-C, bad inputs.
find_package(Boost 1.74 REQUIRED)
geomocap_test(live_library_test SOURCES live_library_test.cc LIBS geomocap::live geomocap::rig nlohmann_json::nlohmann_json opencv_imgproc)
geomocap_test(live_server_test SOURCES ws_server_test.cc LIBS geomocap_live_net Boost::headers nlohmann_json::nlohmann_json)
