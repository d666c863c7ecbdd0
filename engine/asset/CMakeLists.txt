file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(deixis_asset STATIC ${sources})
# libstb: the importer reads image sizes before decoding (stbi_info_from_memory); tinygltf links it too.
find_library(DEIXIS_STB_LIBRARY NAMES stb REQUIRED)
target_link_libraries(deixis_asset PUBLIC deixis_anim nlohmann_json::nlohmann_json
                                   PRIVATE deixis_tinygltf ${DEIXIS_STB_LIBRARY})
# Deixis's own content folder: scenarios anywhere may name the characters and props it ships.
target_compile_definitions(deixis_asset PRIVATE DEIXIS_SHIPPED_CONTENT_DIR="${PROJECT_SOURCE_DIR}/content")
