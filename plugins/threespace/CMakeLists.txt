# Yost Labs 3-Space sensors (firmware 2.x binary protocol) over serial: docs/devices/threespace.md.
# The codec is a library of its own so tests, benchmarks and fuzz targets use it without the driver.
add_library(deixis_threespace_codec STATIC codec.cpp)
target_include_directories(deixis_threespace_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deixis_threespace_codec PUBLIC deixis_device_kit)
set_target_properties(deixis_threespace_codec PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(deixis_threespace_codec PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)

deixis_add_device_plugin(threespace SOURCES threespace.cpp LIBS deixis_threespace_codec deixis_device_kit_serial)
