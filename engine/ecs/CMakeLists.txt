file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(deixis_ecs STATIC ${sources})
target_link_libraries(deixis_ecs PUBLIC deixis_core)
