# deixis_add_plugin(NAME SOURCES... [LIBS ...])
# Plugins are shared libraries with hidden visibility and no GNU unique symbols, so that
# RTLD_LOCAL really isolates them and dlclose really unloads them (-fno-gnu-unique is GCC's;
# clang never makes GNU unique symbols).
function(deixis_add_plugin name)
  cmake_parse_arguments(P "" "OUTPUT_DIR" "SOURCES;LIBS" ${ARGN})
  add_library(${name} MODULE ${P_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugins/include)
  target_link_libraries(${name} PRIVATE ${P_LIBS})
  target_compile_options(${name} PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
  target_link_options(${name} PRIVATE -Wl,--no-undefined)
  if(NOT P_OUTPUT_DIR)
    set(P_OUTPUT_DIR ${DEIXIS_PLUGIN_DIR})
  endif()
  set_target_properties(${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name} LIBRARY_OUTPUT_DIRECTORY ${P_OUTPUT_DIR})
  if(P_OUTPUT_DIR STREQUAL DEIXIS_PLUGIN_DIR)
    set_property(GLOBAL APPEND PROPERTY DEIXIS_PLUGIN_TARGETS ${name})
  endif()
endfunction()

# deixis_add_device_plugin(NAME SOURCES... [LIBS ...]): a device driver on the device kit
# (plugins/kit). LIBS adds deixis_device_kit_serial or deixis_device_kit_hid as needed. The
# kit's symbols stay inside the module; only dx_plugin_negotiate is exported.
function(deixis_add_device_plugin name)
  cmake_parse_arguments(P "" "OUTPUT_DIR" "SOURCES;LIBS" ${ARGN})
  set(output)
  if(P_OUTPUT_DIR)
    set(output OUTPUT_DIR ${P_OUTPUT_DIR})
  endif()
  deixis_add_plugin(${name} SOURCES ${P_SOURCES} LIBS deixis_device_kit ${P_LIBS} ${output})
  target_link_options(${name} PRIVATE -Wl,--exclude-libs,ALL)
endfunction()
