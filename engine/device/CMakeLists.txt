# deixis_device: device slots over the plugin host (watchdog, reopen with back-off, hot reload).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(deixis_device STATIC ${sources})
target_link_libraries(deixis_device PUBLIC deixis_core deixis_plugin_host PRIVATE spdlog::spdlog)
