# engine/device tests (DeviceManager over sim_device and the plugin fixtures of tests/plugin)
# and `deixis devices` end to end through the built binary.
set(DEIXIS_PLUGIN_FIXTURE_DIR ${CMAKE_BINARY_DIR}/tests/plugin/fixtures)
set(device_fixture_targets fixture_good_device fixture_v1_device fixture_throws_in_open fixture_garbage_read
                           fixture_reload_v1 fixture_reload_v2)

add_executable(device_tests device_manager_test.cpp)
target_link_libraries(device_tests PRIVATE deixis_device deixis_plugin_host deixis_core deixis_test_support
                      GTest::gtest_main GTest::gmock)
target_compile_definitions(device_tests PRIVATE DEIXIS_PLUGIN_FIXTURE_DIR="${DEIXIS_PLUGIN_FIXTURE_DIR}")
add_dependencies(device_tests ${device_fixture_targets})
if(TARGET sim_device)
  add_dependencies(device_tests sim_device)  # tests skip, saying why, when it is not built
endif()
gtest_discover_tests(device_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

add_executable(device_cli_tests devices_cli_test.cpp)
target_link_libraries(device_cli_tests PRIVATE deixis_test_support GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(device_cli_tests PRIVATE DEIXIS_PLUGIN_FIXTURE_DIR="${DEIXIS_PLUGIN_FIXTURE_DIR}")
add_dependencies(device_cli_tests deixis ${device_fixture_targets})
gtest_discover_tests(device_cli_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
