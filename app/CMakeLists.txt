# The rbcflow command line. Its output machinery (writer thread, run folder) and the interactive
# worker are a library of their own so that the tests can drive them.
add_library(rbcflow_app STATIC ensemble.cpp findings.cpp gui_model.cpp gui_script.cpp movie.cpp run_output.cpp
  sim_worker.cpp view_renderer.cpp writer_thread.cpp)
target_include_directories(rbcflow_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbcflow_app PUBLIC rbcflow_solver rbcflow_render Threads::Threads)

add_executable(rbcflow main.cpp cmd_run.cpp cmd_validate.cpp cmd_bench.cpp cmd_shape.cpp
  sweep.cpp sweep_mpi.cpp sensitivity.cpp cmd_report.cpp cmd_movie.cpp cmd_render.cpp cmd_plot.cpp cmd_gui.cpp progress.cpp)
# The binary's name for itself (--version, sweep.json, the report): the project version and the
# source tree's commit, refreshed at every build.
set(RBCFLOW_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/rbcflow_version.hpp)
add_custom_target(rbcflow_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${RBCFLOW_VERSION_HEADER} -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${RBCFLOW_VERSION_HEADER})
add_dependencies(rbcflow rbcflow_version)
target_include_directories(rbcflow PRIVATE ${CMAKE_BINARY_DIR}/generated)
# Sweeps over MPI ranks (Open MPI); without MPI, rbcflow sweep runs in one process.
if(MPI_C_FOUND)
  target_link_libraries(rbcflow PRIVATE MPI::MPI_C)
  target_compile_definitions(rbcflow PRIVATE RBCFLOW_HAVE_MPI)
endif()
target_link_libraries(rbcflow PRIVATE rbcflow_app CLI11::CLI11)
# rbcflow bench times the shipped capillary scenes.
target_compile_definitions(rbcflow PRIVATE RBCFLOW_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")

# The interactive window: only this library sees GLFW and ImGui.
if(RBCFLOW_GUI)
  add_library(rbcflow_gui STATIC gui/gui_window.cpp gui/panel.cpp)
  target_link_libraries(rbcflow_gui PUBLIC rbcflow_app PRIVATE glfw PkgConfig::IMGUI
    OpenGL::GL ${CMAKE_DL_LIBS})
  target_link_libraries(rbcflow PRIVATE rbcflow_gui)
  target_compile_definitions(rbcflow PRIVATE RBCFLOW_HAVE_GUI)
endif()
