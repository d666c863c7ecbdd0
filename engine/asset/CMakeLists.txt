file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(deixis_asset STATIC ${sources})
target_link_libraries(deixis_asset PUBLIC deixis_anim nlohmann_json::nlohmann_json PRIVATE deixis_tinygltf)
