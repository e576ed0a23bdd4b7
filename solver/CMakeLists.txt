# The solver library: physics, scene model, diagnostics, HDF5 I/O. No VTK, OpenGL or ImGui here.
# Its folders are layers; a file includes only its own layer and those below it
# (base < model < scene < step < io; tests/layers.cmake checks it, ARCHITECTURE.md "Layers").
add_library(rbcflow_solver
  model/analytic.cpp
  model/fields.cpp
  model/membrane.cpp
  scene/derived.cpp
  scene/scene_check.cpp
  scene/scene_params.cpp
  scene/scene_parse.cpp
  scene/scene_reference.cpp
  scene/scene_write.cpp
  scene/wall_distance.cpp
  step/cluster_pairs.cpp
  step/neighbor_list.cpp
  step/scene_build.cpp
  step/sim_diagnostics.cpp
  step/simulation.cpp
  step/stage_density.cpp
  step/stage_forces.cpp
  step/stage_health.cpp
  step/stage_membrane.cpp
  step/stage_repulsion.cpp
  step/stage_walls.cpp
  step/validation.cpp
  io/checkpoint.cpp
  io/diagnostics.cpp
  io/h5_fields.cpp
  io/h5_output.cpp
  io/series_index.cpp
  io/snapshot.cpp
)
target_include_directories(rbcflow_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbcflow_solver PUBLIC
  Eigen3::Eigen tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX hdf5::hdf5_cpp hdf5::hdf5
  nlohmann_json::nlohmann_json Threads::Threads)
