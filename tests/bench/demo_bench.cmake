# demo_bench.cpp: the stream segmenter (deixis_demo, which needs the gesture module).
if(TARGET deixis_demo)
  target_link_libraries(deixis_benchmarks PRIVATE deixis_demo)
else()
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/demo_bench.cpp PROPERTIES HEADER_FILE_ONLY ON)
endif()
