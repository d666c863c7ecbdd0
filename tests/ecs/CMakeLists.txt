# ECS unit tests. Own CMakeLists so the executable links only what it tests.
file(GLOB ecs_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(ecs_tests ${ecs_test_sources})
target_link_libraries(ecs_tests PRIVATE deixis_ecs deixis_test_support GTest::gtest_main)
gtest_discover_tests(ecs_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
