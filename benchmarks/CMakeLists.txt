# Benchmarks (Google Benchmark). Speed targets are checked here, never by timed tests.
add_executable(bench_mbsim bench_mbsim.cpp)
target_link_libraries(bench_mbsim PRIVATE ridesense::pipeline benchmark::benchmark)
target_compile_definitions(bench_mbsim PRIVATE RIDESENSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
