# device_bench.cpp polls DeviceManager over the sim_device plugin.
target_link_libraries(deixis_benchmarks PRIVATE deixis_device)
if(TARGET sim_device)
  add_dependencies(deixis_benchmarks sim_device)
endif()
