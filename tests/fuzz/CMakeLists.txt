# Fuzzing (issue 13; docs/CONTRIBUTING.md "Fuzzing"). One entry point per parser of outside
# bytes (fuzz_entries.hpp) and the seeds that reach it, shared by
#   fuzz_tests        every build: seeds accepted, tests/fuzz/regressions/ replayed cleanly
#   fuzz_<target>     -DDEIXIS_FUZZ=ON (clang): the libFuzzer executables, in bin/fuzz/
#   fuzz_seeds        -DDEIXIS_FUZZ=ON: writes the seed corpus (tools/fuzz.sh runs it)
# The device codecs come from the plugins' codec libraries, the sources their drivers link.
set(device_codecs deixis_threespace_codec deixis_slimevr_protocol deixis_glove5dt_core deixis_wiimote_driver)
set(have_device_codecs ON)
foreach(codec ${device_codecs})
  if(NOT TARGET ${codec})
    set(have_device_codecs OFF)
  endif()
endforeach()

add_library(deixis_fuzz_entries STATIC registry.cpp entries_files.cpp seeds_files.cpp seeds_devices.cpp)
target_include_directories(deixis_fuzz_entries PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deixis_fuzz_entries PUBLIC deixis_asset deixis_vest deixis_recording deixis_gesture
                                          deixis_test_support SQLite::SQLite3)
if(have_device_codecs)
  target_sources(deixis_fuzz_entries PRIVATE entries_devices.cpp)
  # "glove5dt/codec.hpp": the codecs' headers share file names, so they are named by folder.
  target_include_directories(deixis_fuzz_entries PRIVATE ${PROJECT_SOURCE_DIR}/plugins)
  target_link_libraries(deixis_fuzz_entries PUBLIC ${device_codecs})
  target_compile_definitions(deixis_fuzz_entries PRIVATE DEIXIS_FUZZ_DEVICE_CODECS)
endif()

add_executable(fuzz_tests regression_test.cpp)
target_link_libraries(fuzz_tests PRIVATE deixis_fuzz_entries deixis_test_support GTest::gtest_main)
gtest_discover_tests(fuzz_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

if(DEIXIS_FUZZ)
  set(DEIXIS_FUZZ_TARGETS gltf bvh scenario vest orientation_csv dxrec gesture_db threespace slimevr glove5dt wiimote)
  foreach(name ${DEIXIS_FUZZ_TARGETS})
    add_executable(fuzz_${name} fuzz_main.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE DEIXIS_FUZZ_TARGET="${name}")
    target_link_libraries(fuzz_${name} PRIVATE deixis_fuzz_entries)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${DEIXIS_BIN_DIR}/fuzz)
  endforeach()
  add_executable(fuzz_seeds make_seeds.cpp)
  target_link_libraries(fuzz_seeds PRIVATE deixis_fuzz_entries)
  set_target_properties(fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${DEIXIS_BIN_DIR}/fuzz)
  # `cmake --build DIR --target deixis_fuzz`: every fuzz executable and the seed writer, nothing else.
  list(TRANSFORM DEIXIS_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE fuzz_executables)
  add_custom_target(deixis_fuzz)
  add_dependencies(deixis_fuzz fuzz_seeds ${fuzz_executables})
endif()
