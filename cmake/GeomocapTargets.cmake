# Warnings and sanitizer flags live on INTERFACE targets, never in global flags, so that
# consumers of the installed package do not inherit them.
add_library(geomocap_warnings INTERFACE)
target_compile_options(geomocap_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wconversion -Wsign-conversion
    -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough>
  # GCC 12 reports -Wrestrict falsely inside std::string concatenation (GCC bug 105329).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

add_library(geomocap_sanitize INTERFACE)
if(GEOMOCAP_SANITIZE)
  target_compile_options(geomocap_sanitize INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  target_link_options(geomocap_sanitize INTERFACE -fsanitize=address,undefined)
endif()

# geomocap_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One library per module: geomocap_<name>, alias geomocap::<name>, headers under
# include/geomocap/<name>/.
function(geomocap_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(geomocap_${name} ${ARG_SOURCES})
  add_library(geomocap::${name} ALIAS geomocap_${name})
  target_include_directories(geomocap_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_link_libraries(geomocap_${name}
    PUBLIC ${ARG_PUBLIC_DEPS}
    PRIVATE ${ARG_PRIVATE_DEPS} geomocap_warnings geomocap_sanitize)
  target_compile_features(geomocap_${name} PUBLIC cxx_std_20)
  set_target_properties(geomocap_${name} PROPERTIES EXPORT_NAME ${name})
endfunction()
