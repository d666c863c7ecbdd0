# wiimote: the Nintendo Wii remote through hidapi (docs/devices/wiimote.md).
#   deixis_wiimote_driver  the codec (codec.cpp), the session state machine (protocol.cpp) and
#                          the kit Device over a Transport (device.cpp), linked by the plugin
#                          and by tests/wiimote (which run it over a scripted transport)
#   wiimote                the plugin: config, hidapi transport, open/present (plugin.cpp)
add_library(deixis_wiimote_driver STATIC codec.cpp protocol.cpp device.cpp)
target_include_directories(deixis_wiimote_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deixis_wiimote_driver PUBLIC deixis_device_kit)
set_target_properties(deixis_wiimote_driver PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(deixis_wiimote_driver PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)

deixis_add_device_plugin(wiimote SOURCES plugin.cpp LIBS deixis_wiimote_driver deixis_device_kit_hid)
