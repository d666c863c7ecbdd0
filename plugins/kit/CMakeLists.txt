# The device driver kit: what every device plugin shares, so a driver is its protocol and little
# else. Static, position-independent, hidden visibility; a plugin links what it needs and keeps
# the symbols inside (-Wl,--exclude-libs,ALL, done by deixis_add_device_plugin below).
#   deixis_device_kit         config strings, the dx_device_api table over a C++ Device,
#                             a thread-safe sample queue, monotonic time, reader threads'
#                             names and real-time priority
#   deixis_device_kit_serial  serial ports through libserialport
#   deixis_device_kit_hid     HID devices through hidapi (hidraw backend)
find_package(Threads REQUIRED)

function(deixis_kit_library name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/plugins/include)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${name} PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
endfunction()

deixis_kit_library(deixis_device_kit src/config.cpp src/device_api.cpp src/reader_thread.cpp src/sample_queue.cpp)
target_link_libraries(deixis_device_kit PUBLIC Threads::Threads)

deixis_kit_library(deixis_device_kit_serial src/serial_port.cpp)
target_link_libraries(deixis_device_kit_serial PUBLIC deixis_device_kit PkgConfig::SERIALPORT)

deixis_kit_library(deixis_device_kit_hid src/hid_port.cpp)
target_link_libraries(deixis_device_kit_hid PUBLIC deixis_device_kit PkgConfig::HIDAPI)
