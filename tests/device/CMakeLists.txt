# engine/device tests (DeviceManager over sim_device and the plugin fixtures of tests/plugin)
# and `deixis devices` end to end through the built binary.
set(DEIXIS_PLUGIN_FIXTURE_DIR ${CMAKE_BINARY_DIR}/tests/plugin/fixtures)
set(device_fixture_targets fixture_good_device fixture_v1_device fixture_throws_in_open fixture_garbage_read
                           fixture_reload_v1 fixture_reload_v2)

# A device plugin whose reopens are slow (a serial glove's handshake), for the background
# reopen tests; built with the fixture header of tests/plugin, into this folder's fixtures/.
set(DEIXIS_DEVICE_FIXTURE_DIR ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
deixis_add_plugin(fixture_slow_open SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/slow_open_device.cpp
                  OUTPUT_DIR ${DEIXIS_DEVICE_FIXTURE_DIR})
target_include_directories(fixture_slow_open PRIVATE ${PROJECT_SOURCE_DIR}/tests/plugin/fixtures)

add_executable(device_tests device_manager_test.cpp background_reopen_test.cpp)
target_link_libraries(device_tests PRIVATE deixis_device deixis_plugin_host deixis_core deixis_test_support
                      GTest::gtest_main GTest::gmock)
target_compile_definitions(device_tests PRIVATE DEIXIS_PLUGIN_FIXTURE_DIR="${DEIXIS_PLUGIN_FIXTURE_DIR}"
                           DEIXIS_DEVICE_FIXTURE_DIR="${DEIXIS_DEVICE_FIXTURE_DIR}")
add_dependencies(device_tests ${device_fixture_targets} fixture_slow_open)
if(TARGET sim_device)
  add_dependencies(device_tests sim_device)  # tests skip, saying why, when it is not built
endif()
gtest_discover_tests(device_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

add_executable(device_cli_tests devices_cli_test.cpp)
target_link_libraries(device_cli_tests PRIVATE deixis_test_support GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(device_cli_tests PRIVATE DEIXIS_PLUGIN_FIXTURE_DIR="${DEIXIS_PLUGIN_FIXTURE_DIR}")
add_dependencies(device_cli_tests deixis ${device_fixture_targets})
gtest_discover_tests(device_cli_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# Devices under faults (issue 13): each driver's emulator behind a FaultInjector per unit
# (tests/support/fault_injector.hpp), read through the PluginHost and DeviceManager.
# device_fault_tests: a few seconds per driver; device_fault_soak: the long run, not a ctest
# (docs/devices.md "Faults").
if(TARGET threespace AND TARGET glove5dt AND TARGET slimevr)
  # One library per rig: the glove and SlimeVR emulators each include their own plugin's codec.hpp.
  add_library(deixis_fault_rig_threespace STATIC fault_rig_threespace.cpp)
  target_link_libraries(deixis_fault_rig_threespace PRIVATE deixis_plugin_host deixis_core deixis_test_support)
  add_library(deixis_fault_rig_glove5dt STATIC fault_rig_glove5dt.cpp)
  target_link_libraries(deixis_fault_rig_glove5dt PRIVATE deixis_glove5dt_core deixis_plugin_host deixis_core
                        deixis_test_support GTest::gtest)
  add_library(deixis_fault_rig_slimevr STATIC fault_rig_slimevr.cpp)
  target_link_libraries(deixis_fault_rig_slimevr PRIVATE deixis_slimevr_protocol deixis_plugin_host deixis_core
                        deixis_test_support)
  add_library(deixis_fault_soak STATIC fault_soak.cpp)
  target_link_libraries(deixis_fault_soak PUBLIC deixis_device deixis_plugin_host deixis_core deixis_test_support
                        PRIVATE nlohmann_json::nlohmann_json deixis_fault_rig_threespace deixis_fault_rig_glove5dt
                        deixis_fault_rig_slimevr)

  add_executable(device_fault_tests device_fault_test.cpp)
  target_link_libraries(device_fault_tests PRIVATE deixis_fault_soak GTest::gtest_main)
  add_dependencies(device_fault_tests threespace glove5dt slimevr)
  # RUN_SERIAL: pty bytes reach their reader through a kernel worker thread, and on the CI's
  # 2-core VMs that worker waits in the run queue for up to 2-5 s while other tests keep both
  # cores busy: every pty on the machine stalls at once (an independent canary pty too), which
  # these tests would report as a driver that stopped delivering (docs/devices.md "Faults").
  gtest_discover_tests(device_fault_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES RUN_SERIAL TRUE)

  add_executable(device_fault_soak device_fault_soak.cpp)
  target_link_libraries(device_fault_soak PRIVATE deixis_fault_soak nlohmann_json::nlohmann_json spdlog::spdlog)
  add_dependencies(device_fault_soak threespace glove5dt slimevr)
endif()
