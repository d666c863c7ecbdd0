# Gesture clusters, stroke detection, time warping and the SQLite gesture database.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(deixis_gesture STATIC ${sources})
target_link_libraries(deixis_gesture PUBLIC deixis_anim deixis_asset SQLite::SQLite3)
