# glove5dt: 5DT data gloves over serial (Data Glove 5, Data Glove 16) and USB HID (Data Glove
# 5/14 Ultra). The codecs, the sensor layout and the calibration are a static library of their
# own (no I/O but the calibration file), so tests and fuzzers use them without the plugin.
add_library(deixis_glove5dt_core STATIC codec.cpp layout.cpp calibration.cpp)
target_include_directories(deixis_glove5dt_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deixis_glove5dt_core PUBLIC deixis_device_kit)
set_target_properties(deixis_glove5dt_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(deixis_glove5dt_core PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)

deixis_add_device_plugin(glove5dt SOURCES plugin.cpp glove_device.cpp sources.cpp
                         LIBS deixis_glove5dt_core deixis_device_kit_serial deixis_device_kit_hid)
