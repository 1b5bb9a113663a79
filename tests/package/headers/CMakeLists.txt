# Every public header compiles on its own, from the installed prefix: one generated .cc per
# header (tests/package/CMakeLists.txt writes them), each including only its header, twice.
# Built with -Wall -Wextra -Werror, so a public header also stays free of warnings for users.
cmake_minimum_required(VERSION 3.25)
project(geomocap_header_check LANGUAGES CXX)

find_package(geomocap 0.1 REQUIRED)

file(GLOB sources ${HEADER_SOURCES_DIR}/*.cc)
list(LENGTH sources n)
if(NOT n EQUAL EXPECTED_HEADERS OR n EQUAL 0)
  message(FATAL_ERROR "${n} generated header checks in ${HEADER_SOURCES_DIR}, expected ${EXPECTED_HEADERS}")
endif()
add_library(header_check OBJECT ${sources})
target_link_libraries(header_check PRIVATE geomocap::geomocap)
target_compile_options(header_check PRIVATE -Wall -Wextra -Werror)
# Imported include directories are SYSTEM (-isystem), which would hide our headers' warnings:
# geomocap's targets are made non-system here, Eigen's and OpenCV's stay system.
get_property(imported DIRECTORY PROPERTY IMPORTED_TARGETS)
list(FILTER imported INCLUDE REGEX "^geomocap::")
set_target_properties(${imported} PROPERTIES SYSTEM OFF)
