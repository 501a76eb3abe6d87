find_package(benchmark REQUIRED)
add_executable(seil_bench_sim sim_bench.cc)
target_link_libraries(seil_bench_sim PRIVATE seil_tasks seil_data benchmark::benchmark benchmark::benchmark_main PkgConfig::TCMALLOC)
