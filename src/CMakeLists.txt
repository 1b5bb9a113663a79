# Modules, left to right in the direction data flows; none depends on a module to its right.
add_subdirectory(core)
add_subdirectory(rig)
add_subdirectory(io)
add_subdirectory(media)
add_subdirectory(features)
add_subdirectory(synth)
add_subdirectory(cli)
