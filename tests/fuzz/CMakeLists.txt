# libFuzzer targets for every parser (clang only: -DRBCFLOW_FUZZ=ON with CMAKE_CXX_COMPILER=clang++).
# Each links the solver library (the study target also the study-file library), which this build instruments with ASan and UBSan as well.
foreach(target scene study checkpoint checkpoint_state series_index)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE rbcflow_solver)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
target_link_libraries(fuzz_study PRIVATE rbcflow_study_file)
