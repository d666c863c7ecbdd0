# content_tests: the generated trainer and the scenario files. Its own CMakeLists because it
# links the trainer generator (tools/make_trainer) and adds the regenerate-and-compare test.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(content_tests ${sources})
target_link_libraries(content_tests PRIVATE ${DEIXIS_TEST_LIBS} deixis_trainer_gen deixis_test_support
                      nlohmann_json::nlohmann_json GTest::gtest_main GTest::gmock)
gtest_discover_tests(content_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# The committed trainer.glb must be exactly what the tool writes today.
add_test(NAME content.trainer_regenerate
         COMMAND make_trainer --out ${CMAKE_CURRENT_BINARY_DIR}/trainer.glb
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(content.trainer_regenerate PROPERTIES FIXTURES_SETUP trainer_regenerated)
add_test(NAME content.trainer_matches_committed
         COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_CURRENT_BINARY_DIR}/trainer.glb
                 ${PROJECT_SOURCE_DIR}/content/characters/trainer.glb)
set_tests_properties(content.trainer_matches_committed PROPERTIES FIXTURES_REQUIRED trainer_regenerated)
