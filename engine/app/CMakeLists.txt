# The `deixis` executable. Every file in commands/ adds one subcommand.
file(GLOB DEIXIS_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
if(NOT TARGET deixis_runtime)
  list(FILTER DEIXIS_COMMAND_SOURCES EXCLUDE REGEX "/(run|demonstrate)\\.cpp$")  # both are the runtime
endif()
add_executable(deixis main.cpp ${DEIXIS_COMMAND_SOURCES})
if(TARGET deixis_runtime)
  # `deixis run`: the runtime, with pointing as its systems (blend.inverse via engine/ops).
  # Demonstration (`deixis demonstrate`, `deixis run --demonstrate`): engine/demo through its systems.
  target_sources(deixis PRIVATE pointing_session.cpp pointing_systems.cpp demonstration_feature.cpp
                                sequence_player.cpp)  # `run --sequence`, the Sequence panel
  target_link_libraries(deixis PRIVATE deixis_runtime deixis_demo deixis_editor_ui)  # deixis_editor_ui: `run --edit`
endif()
target_compile_definitions(deixis PRIVATE DEIXIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                          DEIXIS_VERSION="${PROJECT_VERSION}")
# Animation code only through plugin operations (deixis_ops): no plugins/ library is linked.
target_link_libraries(deixis PRIVATE deixis_core deixis_anim deixis_asset deixis_plugin_host deixis_device deixis_ops deixis_device_recorder deixis_vest
                                     CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
foreach(optional_lib deixis_gesture deixis_render)
  if(TARGET ${optional_lib})
    target_link_libraries(deixis PRIVATE ${optional_lib})
  endif()
endforeach()
