# The device driver kit (plugins/kit): config strings, the sample queue, serial ports on ptys,
# the hidapi "not found" path, and a kit driver loaded through the real host.
if(NOT TARGET deixis_device_kit)
  return()  # -DDEIXIS_BUILD_PLUGINS=OFF
endif()
set(kit_fixture_dir ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
deixis_add_device_plugin(fixture_kit_device SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/kit_device.cpp
                         OUTPUT_DIR ${kit_fixture_dir})

add_executable(kit_tests config_test.cpp sample_queue_test.cpp serial_port_test.cpp hid_port_test.cpp reader_thread_test.cpp
               device_api_test.cpp)
target_link_libraries(kit_tests PRIVATE deixis_device_kit_serial deixis_device_kit_hid deixis_device
                      deixis_plugin_host deixis_core deixis_test_support GTest::gtest_main)
target_compile_definitions(kit_tests PRIVATE DEIXIS_KIT_FIXTURE="${kit_fixture_dir}/fixture_kit_device.so")
add_dependencies(kit_tests fixture_kit_device)
gtest_discover_tests(kit_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
