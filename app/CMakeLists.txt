# The rbcflow command line.
add_executable(rbcflow main.cpp cmd_run.cpp cmd_validate.cpp cmd_bench.cpp cmd_shape.cpp cmd_sweep.cpp cmd_render.cpp cmd_plot.cpp
  progress.cpp)
target_include_directories(rbcflow PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(rbcflow PRIVATE rbcflow_solver rbcflow_render CLI11::CLI11)
