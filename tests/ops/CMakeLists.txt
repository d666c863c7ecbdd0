# ops_cli_tests: the deixis binary reaches animation code only through plugin operations:
# a missing operation is one clear line and exit 1, and `nm` finds no plugin symbol in it.
# Engine-only (also with -DDEIXIS_BUILD_PLUGINS=OFF); the cases that need plugins skip.
add_executable(ops_cli_tests ${CMAKE_CURRENT_SOURCE_DIR}/ops_cli_test.cpp)
target_link_libraries(ops_cli_tests PRIVATE deixis_test_support GTest::gtest_main)
add_dependencies(ops_cli_tests deixis)
gtest_discover_tests(ops_cli_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
