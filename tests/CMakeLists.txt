find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(rbcflow_tests
  test_capillary.cpp
  test_bounds.cpp
  test_cells.cpp
  test_cli.cpp
  test_ensemble.cpp
  test_eos.cpp
  test_gui.cpp
  test_h5_output.cpp
  test_kernel.cpp
  test_layers.cpp
  test_coordinator.cpp
  test_membrane.cpp
  test_movie.cpp
  test_neighbors.cpp
  test_output.cpp
  test_readme.cpp
  test_render.cpp
  test_scene.cpp
  test_stenosis.cpp
  test_transport.cpp
  test_shear.cpp
  test_simulation.cpp
  test_study.cpp
  test_sweep.cpp
  test_findings.cpp
  test_worker.cpp
)
target_link_libraries(rbcflow_tests PRIVATE rbcflow_studies rbcflow_interactive GTest::gtest_main)
target_compile_definitions(rbcflow_tests PRIVATE
  RBCFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RBCFLOW_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  RBCFLOW_BINARY="$<TARGET_FILE:rbcflow>")
if(RBCFLOW_GUI)
  target_compile_definitions(rbcflow_tests PRIVATE RBCFLOW_HAVE_GUI)
endif()
if(MPI_C_FOUND)
  target_compile_definitions(rbcflow_tests PRIVATE RBCFLOW_HAVE_MPI)
endif()
add_dependencies(rbcflow_tests rbcflow)
# One OpenMP thread per test: ctest -j2 runs two tests on the two cores, and two 2-thread teams
# on two cores spin at every barrier (a coarse capillary run took 440 s instead of 45 s).
# Tests that compare thread counts set them themselves. No test may hold CI for more than 15 min.
gtest_discover_tests(rbcflow_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1"
  TIMEOUT 900)
