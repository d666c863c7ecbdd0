# The scenario editor (engine/editor): the edit model and the handles' math without a window
# (editor_tests), and the editor in a real window under Xvfb driven by xdotool
# (editor_window_tests, tests/xinput's X session helpers; skipped, saying why, without them).
if(NOT TARGET deixis_editor)
  return()
endif()
add_executable(editor_tests edit_session_test.cpp gizmo_test.cpp sequence_edit_test.cpp)
target_link_libraries(editor_tests PRIVATE deixis_editor deixis_test_support GTest::gtest_main)
gtest_discover_tests(editor_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

add_executable(editor_window_tests editor_window_test.cpp sequence_window_test.cpp ${PROJECT_SOURCE_DIR}/tests/xinput/x_session.cpp)
target_include_directories(editor_window_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/xinput)
target_link_libraries(editor_window_tests PRIVATE deixis_editor deixis_test_support GTest::gtest_main)
add_dependencies(editor_window_tests deixis_shaders)
if(TARGET deixis)
  add_dependencies(editor_window_tests deixis)
endif()
gtest_discover_tests(editor_window_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"
                                TIMEOUT 300
                                RESOURCE_LOCK deixis_xvfb)  # one Xvfb -displayfd start at a time (tests/xinput)
