# arm_limits_tests: a character's arm limits (deixis/asset/arm_limits.hpp): the format, the
# scenario's character `ik_limits`, `point`/`run --ik-limits`, and run's --demonstrate --character.
# The defaults are checked against the ik plugin's humanoid table: not built without the plugins.
if(NOT TARGET deixis_ik)  # -DDEIXIS_BUILD_PLUGINS=OFF
  message(STATUS "tests/arm_limits: skipped (DEIXIS_BUILD_PLUGINS=OFF)")
  return()
endif()
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(arm_limits_tests ${sources})
target_link_libraries(arm_limits_tests PRIVATE ${DEIXIS_TEST_LIBS} deixis_ops deixis_ik deixis_test_support
                      GTest::gtest_main GTest::gmock)
add_dependencies(arm_limits_tests inverse_blending ik mirror deixis)
gtest_discover_tests(arm_limits_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")
