# Runtime tests: the ECS-driven app loop, offscreen on lavapipe, with sim_device from
# bin/plugins (skipped with a reason when plugins are not built).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(runtime_tests ${sources})
target_link_libraries(runtime_tests PRIVATE ${DEIXIS_TEST_LIBS} deixis_runtime deixis_test_support
                                            GTest::gtest_main GTest::gmock)
add_dependencies(runtime_tests deixis_shaders)
if(TARGET sim_device)
  add_dependencies(runtime_tests sim_device)
endif()
gtest_discover_tests(runtime_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"
                                TIMEOUT 300)
