# runtime_bench.cpp: the ECS runtime's systems.
target_link_libraries(deixis_benchmarks PRIVATE deixis_runtime)
