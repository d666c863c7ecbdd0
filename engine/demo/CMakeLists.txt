# deixis_demo: programming by demonstration. Segmentation of the mapped motion stream into
# pointing candidates, their alignment to a cluster, and the demonstration session that turns
# commands (Wii remote buttons, keys, --auto) into gesture-database changes.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT sources)
  return()  # the module is being written
endif()
add_library(deixis_demo STATIC ${sources})
target_link_libraries(deixis_demo PUBLIC deixis_core deixis_anim deixis_gesture PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
