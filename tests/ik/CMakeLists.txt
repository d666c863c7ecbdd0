# ik_tests: the arm IK solver (deixis_ik) and the `ik` plugin.
if(NOT TARGET deixis_ik)  # -DDEIXIS_BUILD_PLUGINS=OFF
  return()
endif()
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT sources)
  return()
endif()
add_executable(ik_tests ${sources})
target_link_libraries(ik_tests PRIVATE deixis_ik deixis_plugin_host deixis_asset deixis_anim deixis_core deixis_test_support
                      nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS} GTest::gtest_main GTest::gmock)
target_include_directories(ik_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins/include)
add_dependencies(ik_tests ik)
gtest_discover_tests(ik_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
