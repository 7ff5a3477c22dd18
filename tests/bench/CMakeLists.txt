find_package(benchmark REQUIRED)

add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE accelcal::core benchmark::benchmark_main)
accelcal_core_warnings(bench_core)
