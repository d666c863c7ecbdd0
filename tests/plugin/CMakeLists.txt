# Plugin host tests. The fixtures are deliberately broken (and two good) plugins, built into a
# test folder so they never land in the real bin/plugins/.
set(DEIXIS_PLUGIN_FIXTURE_DIR ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
set(fixture_targets)
foreach(fixture good_animation good_device host_checks no_entry abi_mismatch abi_liar init_fails
                dup_a dup_b small_struct v1_device throws_in_open garbage_read)
  deixis_add_plugin(fixture_${fixture} SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/${fixture}.cpp
                    OUTPUT_DIR ${DEIXIS_PLUGIN_FIXTURE_DIR})
  list(APPEND fixture_targets fixture_${fixture})
endforeach()

# One device plugin built as two versions under one name, in its own folder (a second
# plugin of the same name in fixtures/ would fail to load there): the hot-reload tests swap
# one file for the other.
foreach(version 1 2)
  deixis_add_plugin(fixture_reload_v${version} SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/reload_device.cpp
                    OUTPUT_DIR ${DEIXIS_PLUGIN_FIXTURE_DIR}/reload)
  target_compile_definitions(fixture_reload_v${version} PRIVATE FIXTURE_VERSION="${version}")
  list(APPEND fixture_targets fixture_reload_v${version})
endforeach()

# A library with an unresolved symbol: built without --no-undefined, so only dlopen(RTLD_NOW)
# notices.
add_library(fixture_unresolved MODULE ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/unresolved.cpp)
target_include_directories(fixture_unresolved PRIVATE ${PROJECT_SOURCE_DIR}/plugins/include)
target_compile_options(fixture_unresolved PRIVATE -fvisibility=hidden $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
set_target_properties(fixture_unresolved PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${DEIXIS_PLUGIN_FIXTURE_DIR})
list(APPEND fixture_targets fixture_unresolved)

# A file named .so that is not a library at all.
file(MAKE_DIRECTORY ${DEIXIS_PLUGIN_FIXTURE_DIR})
file(WRITE ${DEIXIS_PLUGIN_FIXTURE_DIR}/fixture_not_elf.so "this is not a shared library\n")

# The ABI header must stay plain C.
add_library(plugin_header_c_check OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/header_check.c)
target_include_directories(plugin_header_c_check PRIVATE ${PROJECT_SOURCE_DIR}/plugins/include)
set_target_properties(plugin_header_c_check PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(plugin_header_c_check PRIVATE -pedantic -Werror)

# Host library tests (no deixis binary needed).
file(GLOB plugin_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER plugin_test_sources EXCLUDE REGEX "cli_test\\.cpp$")
add_executable(plugin_tests ${plugin_test_sources})
target_link_libraries(plugin_tests PRIVATE deixis_plugin_host deixis_core deixis_test_support GTest::gtest_main
                      GTest::gmock ${CMAKE_DL_LIBS})
target_compile_definitions(plugin_tests PRIVATE DEIXIS_PLUGIN_FIXTURE_DIR="${DEIXIS_PLUGIN_FIXTURE_DIR}")
add_dependencies(plugin_tests ${fixture_targets} plugin_header_c_check)
if(TARGET sim_device)
  add_dependencies(plugin_tests sim_device)
endif()
gtest_discover_tests(plugin_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# `deixis plugins` end to end: runs the built binary.
add_executable(plugin_cli_tests ${CMAKE_CURRENT_SOURCE_DIR}/plugins_cli_test.cpp)
target_link_libraries(plugin_cli_tests PRIVATE deixis_test_support GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(plugin_cli_tests PRIVATE DEIXIS_PLUGIN_FIXTURE_DIR="${DEIXIS_PLUGIN_FIXTURE_DIR}")
add_dependencies(plugin_cli_tests deixis ${fixture_targets})
gtest_discover_tests(plugin_cli_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
