# Benchmarks (Google Benchmark). Speed targets are checked here, never by timed tests.
add_executable(bench_mbsim bench_mbsim.cpp)
target_link_libraries(bench_mbsim PRIVATE ridesense::pipeline benchmark::benchmark)
target_compile_definitions(bench_mbsim PRIVATE RIDESENSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(bench_estimation bench_estimation.cpp)
target_link_libraries(bench_estimation PRIVATE ridesense::pipeline ridesense::reduced_fit benchmark::benchmark)
target_compile_definitions(bench_estimation PRIVATE RIDESENSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
