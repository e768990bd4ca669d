# Benchmarks: Google Benchmark micro-benchmarks and the hairbench scenario runner.
find_package(benchmark REQUIRED)
add_executable(hairsim_microbench microbench.cc)
target_link_libraries(hairsim_microbench PRIVATE hairsim::sim_internals hairsim::renderer benchmark::benchmark
  hairsim_warnings)
add_executable(hairbench hairbench.cc)
target_link_libraries(hairbench PRIVATE hairsim_service hairsim_warnings)
add_executable(hairsim_store_bench store_bench.cc)
target_link_libraries(hairsim_store_bench PRIVATE hairsim_service benchmark::benchmark
  hairsim_warnings)
