cmake_minimum_required(VERSION 3.25)
project(deixis VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(DEIXIS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DEIXIS_BUILD_TESTS "Build tests" ON)
option(DEIXIS_BUILD_BENCHMARKS "Build benchmarks" ON)
# OFF: the engine, the deixis executable and the engine-only tests build without plugins/;
# commands that need an operation then say which one is missing.
option(DEIXIS_BUILD_PLUGINS "Build the plugins in plugins/" ON)

if(DEIXIS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

# Everything the executable finds at run time sits next to it: bin/deixis, bin/plugins/, bin/shaders/.
set(DEIXIS_BIN_DIR ${CMAKE_BINARY_DIR}/bin)
set(DEIXIS_PLUGIN_DIR ${DEIXIS_BIN_DIR}/plugins)
set(DEIXIS_SHADER_DIR ${DEIXIS_BIN_DIR}/shaders)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${DEIXIS_BIN_DIR})

include(cmake/Dependencies.cmake)
include(cmake/Plugins.cmake)

add_subdirectory(engine)
if(DEIXIS_BUILD_PLUGINS)
  add_subdirectory(plugins)
endif()
add_subdirectory(shaders)
add_subdirectory(tools)

if(DEIXIS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Building deixis builds every plugin and shader it loads at run time.
get_property(plugin_targets GLOBAL PROPERTY DEIXIS_PLUGIN_TARGETS)
if(plugin_targets)
  add_dependencies(deixis ${plugin_targets})
endif()
if(TARGET deixis_shaders)
  add_dependencies(deixis deixis_shaders)
endif()
