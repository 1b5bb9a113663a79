# A project outside geomocap's build, as a user would write it: find the installed package,
# link a few modules, read the installed rigs/. Configured and run by ../run_consumer.cmake.
cmake_minimum_required(VERSION 3.25)
project(geomocap_consumer LANGUAGES CXX)

find_package(geomocap 0.1 REQUIRED)

add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE
  geomocap::rig geomocap::export_bvh geomocap::export_gltf geomocap::export_assimp geomocap::check)
target_compile_definitions(consumer PRIVATE CONSUMER_RIGS_DIR="${geomocap_RIGS_DIR}")
