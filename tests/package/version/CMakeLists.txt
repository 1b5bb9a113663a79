# find_package(geomocap <REQUESTED_VERSION>) against the installed package; ../run_consumer.cmake
# expects it to fail for versions the version file must refuse.
cmake_minimum_required(VERSION 3.25)
project(geomocap_version_check LANGUAGES NONE)
find_package(geomocap ${REQUESTED_VERSION} REQUIRED)
