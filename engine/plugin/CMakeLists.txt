file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(deixis_plugin_host STATIC ${sources})
target_include_directories(deixis_plugin_host PUBLIC ${PROJECT_SOURCE_DIR}/plugins/include)
target_link_libraries(deixis_plugin_host PUBLIC deixis_core PRIVATE ${CMAKE_DL_LIBS} spdlog::spdlog)
