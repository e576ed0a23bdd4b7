# The rbcflow command line: options in, a library call, an exit code out.
add_executable(rbcflow main.cpp cmd_run.cpp cmd_check.cpp cmd_validate.cpp cmd_bench.cpp cmd_shape.cpp
  cmd_report.cpp cmd_movie.cpp cmd_render.cpp cmd_plot.cpp cmd_gui.cpp progress.cpp)
add_dependencies(rbcflow rbcflow_version)
target_include_directories(rbcflow PRIVATE ${RBCFLOW_VERSION_DIR})
target_link_libraries(rbcflow PRIVATE rbcflow_studies rbcflow_interactive CLI11::CLI11)
if(MPI_C_FOUND)
  target_link_libraries(rbcflow PRIVATE MPI::MPI_C)
endif()
# The interactive window, when built.
if(RBCFLOW_GUI)
  target_link_libraries(rbcflow PRIVATE rbcflow_gui)
  target_compile_definitions(rbcflow PRIVATE RBCFLOW_HAVE_GUI)
endif()
# The binary stays at build/app/rbcflow, where the README and users' scripts run it.
set_target_properties(rbcflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/app)
