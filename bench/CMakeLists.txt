# bench/ — benchmarks (Google Benchmark and timing scripts); never part of the test suite.
find_package(benchmark REQUIRED)
add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE tabletsim_core benchmark::benchmark)
add_executable(bench_die bench_die.cpp)
target_link_libraries(bench_die PRIVATE tabletsim_core)
add_executable(bench_flat bench_flat.cpp)
target_link_libraries(bench_flat PRIVATE tabletsim_core)
