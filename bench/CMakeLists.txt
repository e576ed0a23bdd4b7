# Google Benchmark micro-benchmarks (not part of the test suite): ./build/bench/rbcflow_microbench
find_package(benchmark REQUIRED)
add_executable(rbcflow_microbench bench_step.cpp)
target_link_libraries(rbcflow_microbench PRIVATE rbcflow_solver benchmark::benchmark)
target_compile_definitions(rbcflow_microbench PRIVATE RBCFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
