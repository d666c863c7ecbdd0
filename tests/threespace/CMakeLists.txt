# The threespace plugin (plugins/threespace): its codec, and the real plugin end to end through
# the plugin host, DeviceManager and `deixis devices probe` against a 3-Space emulator on ptys
# (emulator.hpp). threespace_soak: the long-run measurement (rate, loss, CPU, latency).
if(NOT TARGET threespace)
  return()  # -DDEIXIS_BUILD_PLUGINS=OFF
endif()
add_executable(threespace_tests codec_test.cpp threespace_test.cpp)
target_link_libraries(threespace_tests PRIVATE deixis_threespace_codec deixis_device deixis_plugin_host deixis_core
                      deixis_test_support GTest::gtest_main nlohmann_json::nlohmann_json)
add_dependencies(threespace_tests threespace)
if(TARGET deixis)
  add_dependencies(threespace_tests deixis)  # the probe test runs the binary
endif()
gtest_discover_tests(threespace_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     TEST_FILTER "ThreeSpaceCodec.*")
# RUN_SERIAL: the driver's own deadlines (a firmware query repeated after 200 ms, a reset after
# 1 s) and the probe's 1.5 s window meet pty bytes that a loaded 2-core VM holds back for seconds
# (docs/devices.md "Faults"): a repeated query breaks the handshake's byte order, its late answer
# counts as an error, the probe comes up short.
gtest_discover_tests(threespace_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     TEST_FILTER "ThreeSpace.*" PROPERTIES RUN_SERIAL TRUE)

add_executable(threespace_soak threespace_soak.cpp)
target_link_libraries(threespace_soak PRIVATE deixis_plugin_host deixis_core deixis_test_support)
add_dependencies(threespace_soak threespace)
