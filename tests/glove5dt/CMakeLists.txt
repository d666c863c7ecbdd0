# glove5dt: codecs and calibration as units, the real plugin end to end over pseudo-terminals
# (serial gloves played by an emulator), through the PluginHost and DeviceManager and through
# `deixis devices probe`; the HID "not found" path and, where /dev/uhid exists, a virtual USB glove.
if(NOT TARGET glove5dt)
  return()  # -DDEIXIS_BUILD_PLUGINS=OFF
endif()
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(glove5dt_tests ${sources})
target_link_libraries(glove5dt_tests PRIVATE deixis_glove5dt_core deixis_device deixis_plugin_host deixis_anim deixis_core
                      deixis_test_support GTest::gtest_main nlohmann_json::nlohmann_json)
add_dependencies(glove5dt_tests glove5dt deixis)
gtest_discover_tests(glove5dt_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     TEST_FILTER "-Glove5dtSerial.*:Glove5dtProbe.*")
# RUN_SERIAL: the driver answers its handshake within 1 s, the silence test expects nothing for
# 0.3 s after 0.1 s of flushing, the probe counts samples in 1 s: all over ptys, which a loaded
# 2-core VM holds back for seconds (docs/devices.md "Faults").
gtest_discover_tests(glove5dt_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     TEST_FILTER "Glove5dtSerial.*:Glove5dtProbe.*" PROPERTIES RUN_SERIAL TRUE)
