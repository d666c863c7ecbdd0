# blend_tests: inverse blending (plugins/inverse_blending). Its own CMakeLists because it links
# the plugin's static library, which the shared test library list does not carry.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(blend_tests ${sources})
target_link_libraries(blend_tests PRIVATE ${DEIXIS_TEST_LIBS} deixis_inverse_blending deixis_test_support
                                          $<TARGET_NAME_IF_EXISTS:deixis_blend_source>
                                          GTest::gtest_main GTest::gmock)
if(TARGET inverse_blending)
  add_dependencies(blend_tests inverse_blending)
endif()
gtest_discover_tests(blend_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# tests/bench (globbed *_bench.cpp, added before this folder) may hold blend_bench.
foreach(bench_target blend_bench deixis_benchmarks benchmarks)
  if(TARGET ${bench_target})
    target_link_libraries(${bench_target} PRIVATE deixis_inverse_blending)
    target_include_directories(${bench_target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
endforeach()
