# Renderer tests. Like the default folder rule, plus: the golden-image folder, the shaders built
# first, and a longer timeout (lavapipe with validation, Xvfb).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(render_tests ${sources})
target_link_libraries(render_tests PRIVATE ${DEIXIS_TEST_LIBS} deixis_render deixis_test_support
                                           GTest::gtest_main GTest::gmock)
target_compile_definitions(render_tests PRIVATE DEIXIS_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/golden")
# The command tests run bin/deixis, which a full build makes; only the shaders are forced here
# (deixis also waits for every plugin, and one broken plugin should not block these tests).
add_dependencies(render_tests deixis_shaders)
gtest_discover_tests(render_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"
                                TIMEOUT 300)
