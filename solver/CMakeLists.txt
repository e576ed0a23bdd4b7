# The solver library: physics, scene model, diagnostics, HDF5 I/O. No VTK, OpenGL or ImGui here.
add_library(rbcflow_solver
  analytic.cpp
  checkpoint.cpp
  derived.cpp
  h5_output.cpp
  h5_fields.cpp
  membrane.cpp
  neighbor_list.cpp
  cluster_pairs.cpp
  scene_params.cpp
  scene_parse.cpp
  scene_check.cpp
  scene_write.cpp
  series_index.cpp
  simulation.cpp
  scene_build.cpp
  stage_density.cpp
  stage_walls.cpp
  stage_forces.cpp
  stage_membrane.cpp
  stage_repulsion.cpp
  stage_health.cpp
  sim_diagnostics.cpp
  snapshot.cpp
  study.cpp
  validation.cpp
  scene_reference.cpp
)
target_include_directories(rbcflow_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbcflow_solver PUBLIC
  Eigen3::Eigen tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX hdf5::hdf5_cpp hdf5::hdf5
  nlohmann_json::nlohmann_json Threads::Threads)
