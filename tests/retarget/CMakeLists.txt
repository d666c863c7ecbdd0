# retarget_tests: retargeting gesture clusters by humanoid roles (plugins/retarget) through the
# operation motion.retarget (engine/ops) and the commands point and run. Needs the plugins: not
# built with -DDEIXIS_BUILD_PLUGINS=OFF.
if(NOT TARGET deixis_retarget)
  message(STATUS "tests/retarget: skipped (DEIXIS_BUILD_PLUGINS=OFF)")
  return()
endif()
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(retarget_tests ${sources})
target_link_libraries(retarget_tests PRIVATE ${DEIXIS_TEST_LIBS} deixis_ops deixis_test_support GTest::gtest_main GTest::gmock)
add_dependencies(retarget_tests retarget inverse_blending ik mirror deixis)
gtest_discover_tests(retarget_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")
