# make_trainer: generates content/characters/trainer.glb (see docs/content.md).
# The library holds the rig table, the body builder and the .glb writer, so tests can
# regenerate the file in-process and check it against the rig.
add_library(deixis_trainer_gen STATIC trainer_rig.cpp trainer_mesh.cpp trainer_glb.cpp)
target_include_directories(deixis_trainer_gen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deixis_trainer_gen PUBLIC deixis_anim PRIVATE nlohmann_json::nlohmann_json)

add_executable(make_trainer main.cpp)
target_link_libraries(make_trainer PRIVATE deixis_trainer_gen)

# `cmake --build build --target regenerate_trainer` rewrites the committed file.
add_custom_target(regenerate_trainer
  COMMAND make_trainer --out ${PROJECT_SOURCE_DIR}/content/characters/trainer.glb
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Regenerating content/characters/trainer.glb")
