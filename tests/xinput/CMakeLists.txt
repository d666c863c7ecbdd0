# Real X input events in a real window (docs/CONTRIBUTING.md, "Window tests"): `deixis run` under
# a private Xvfb, driven by xdotool. Skipped, saying why, without Xvfb, xdotool or sim_device.
add_executable(xinput_tests record_calibrate_test.cpp demonstration_keys_test.cpp x_session.cpp)
target_link_libraries(xinput_tests PRIVATE deixis_test_support GTest::gtest_main nlohmann_json::nlohmann_json)
add_dependencies(xinput_tests deixis_shaders)
foreach(target deixis sim_device)
  if(TARGET ${target})
    add_dependencies(xinput_tests ${target})
  endif()
endforeach()
gtest_discover_tests(xinput_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"
                                TIMEOUT 300
                                # One X server start at a time: two Xvfb -displayfd starting together
                                # can race for the same display number (seen in CI: ":0" refused).
                                RESOURCE_LOCK deixis_xvfb)
