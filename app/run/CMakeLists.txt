# One run of a scene: the driver every caller runs the solver through, its output folder's
# files on a writer thread, the movie encoder; and the speed bench of the solver.
add_library(rbcflow_run STATIC run_driver.cpp folder_lock.cpp run_output.cpp writer_thread.cpp movie.cpp
  bench.cpp)
target_include_directories(rbcflow_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbcflow_run PUBLIC rbcflow_solver rbcflow_render Threads::Threads)
# The bench times the shipped two-cell capillary.
target_compile_definitions(rbcflow_run PRIVATE RBCFLOW_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")
