# make_gestures: generates content/gestures/default.db, the default `point` cluster of the
# trainer (docs/gestures.md). Deterministic: a fixed seed and no timestamps.
add_executable(make_gestures main.cpp pointing_synth.cpp)
target_include_directories(make_gestures PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(make_gestures PRIVATE deixis_gesture deixis_asset deixis_anim)

# `cmake --build build --target regenerate_gestures` rewrites the committed file.
add_custom_target(regenerate_gestures
  COMMAND make_gestures --character ${PROJECT_SOURCE_DIR}/content/characters/trainer.glb
                        --out ${PROJECT_SOURCE_DIR}/content/gestures/default.db
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Regenerating content/gestures/default.db")
