# The rbcflow application, in four libraries and the command line over them (ARCHITECTURE.md,
# "Layers"): run/ (a run's driver and output folder), studies/ (study files, sweeps, findings,
# the report), interactive/ (the window's worker, model and script; gui/ sees GLFW and ImGui)
# and cli/ (the rbcflow binary: one cmd_*.cpp per command).

# The binary's name for itself (--version, sweep.json, the report): the project version and the
# source tree's commit, refreshed at every build.
set(RBCFLOW_VERSION_DIR ${CMAKE_BINARY_DIR}/generated)
set(RBCFLOW_VERSION_HEADER ${RBCFLOW_VERSION_DIR}/rbcflow_version.hpp)
add_custom_target(rbcflow_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${RBCFLOW_VERSION_HEADER} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/version.cmake
  BYPRODUCTS ${RBCFLOW_VERSION_HEADER})

add_subdirectory(run)
add_subdirectory(studies)
add_subdirectory(interactive)
add_subdirectory(cli)
