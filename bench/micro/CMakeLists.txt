# Micro-benchmarks: built only on request (bench/micro.sh), so the test build stays short.
find_package(benchmark REQUIRED)
add_executable(micro_benchmarks EXCLUDE_FROM_ALL micro_benchmarks.cc)
target_link_libraries(micro_benchmarks PRIVATE lvba_visual lvba_lidar lvba_evaluation benchmark::benchmark)
