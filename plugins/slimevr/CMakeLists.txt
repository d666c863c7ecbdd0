# slimevr: SlimeVR trackers over UDP (docs/devices/slimevr.md). The protocol (codec, sites,
# tracker hub) is a static library without sockets, shared by the plugin, its tests, the
# benchmark and later fuzz targets; the plugin adds the UDP socket and the kit glue.
add_library(deixis_slimevr_protocol STATIC codec.cpp sites.cpp tracker_hub.cpp)
target_include_directories(deixis_slimevr_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deixis_slimevr_protocol PUBLIC deixis_device_kit)
set_target_properties(deixis_slimevr_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(deixis_slimevr_protocol PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)

deixis_add_device_plugin(slimevr SOURCES slimevr.cpp udp_socket.cpp LIBS deixis_slimevr_protocol)
