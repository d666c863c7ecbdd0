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

# Fuzzing (issue 13, docs/CONTRIBUTING.md "Fuzzing"): the libFuzzer targets in tests/fuzz. Every
# library is built with ASan, UBSan (a finding aborts) and libFuzzer's coverage instrumentation,
# so build only the fuzz_* targets in such a build folder (tools/fuzz.sh does).
option(DEIXIS_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(DEIXIS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DEIXIS_FUZZ=ON needs clang (libFuzzer comes with it), but the compilers are "
                        "${CMAKE_C_COMPILER_ID}/${CMAKE_CXX_COMPILER_ID}: configure a fresh build folder with "
                        "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ (Debian: clang libclang-rt-14-dev)")
  endif()
  if(NOT DEIXIS_BUILD_TESTS OR NOT DEIXIS_BUILD_PLUGINS)
    message(FATAL_ERROR "DEIXIS_FUZZ=ON needs DEIXIS_BUILD_TESTS=ON and DEIXIS_BUILD_PLUGINS=ON "
                        "(the targets live in tests/fuzz and fuzz the plugins' device codecs)")
  endif()
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=fuzzer)
  check_cxx_source_compiles("#include <cstddef>
    #include <cstdint>
    extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }" DEIXIS_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(NOT DEIXIS_HAVE_LIBFUZZER)
    message(FATAL_ERROR "DEIXIS_FUZZ=ON: clang cannot link -fsanitize=fuzzer "
                        "(libclang_rt.fuzzer is missing; Debian 12: apt-get install libclang-rt-14-dev)")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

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
