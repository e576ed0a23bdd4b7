# The studies: study files (a library of their own that the fuzz build links alone), the plan
# of a sweep, the coordinator and its MPI transport, the ensemble of replicas, the findings,
# the sensitivity bench.
add_library(rbcflow_study_file STATIC study.cpp)
target_include_directories(rbcflow_study_file PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbcflow_study_file PUBLIC rbcflow_solver)
if(RBCFLOW_FUZZ)
  return()
endif()

add_library(rbcflow_studies STATIC sweep.cpp sweep_record.cpp sweep_mpi.cpp ensemble.cpp findings.cpp report.cpp replicas.cpp convergence.cpp
  sensitivity.cpp)
target_link_libraries(rbcflow_studies PUBLIC rbcflow_study_file rbcflow_run)
add_dependencies(rbcflow_studies rbcflow_version)
target_include_directories(rbcflow_studies PRIVATE ${RBCFLOW_VERSION_DIR})
# Sweeps over MPI ranks (Open MPI); without MPI, rbcflow sweep runs in one process.
if(MPI_C_FOUND)
  target_link_libraries(rbcflow_studies PRIVATE MPI::MPI_C)
  target_compile_definitions(rbcflow_studies PUBLIC RBCFLOW_HAVE_MPI)
endif()
# bench --sensitivity runs the shipped two-cell capillary by default.
target_compile_definitions(rbcflow_studies PRIVATE RBCFLOW_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")
