# mirror_tests: motion mirroring (deixis_mirror) and the `mirror` plugin.
if(NOT TARGET deixis_mirror)  # -DDEIXIS_BUILD_PLUGINS=OFF
  return()
endif()
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT sources)
  return()
endif()
add_executable(mirror_tests ${sources})
target_link_libraries(mirror_tests PRIVATE deixis_mirror deixis_asset deixis_anim deixis_core deixis_test_support
                      ${CMAKE_DL_LIBS} GTest::gtest_main GTest::gmock)
target_include_directories(mirror_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins/include ${PROJECT_SOURCE_DIR}/tests/ik)
add_dependencies(mirror_tests mirror)
gtest_discover_tests(mirror_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
