include(GoogleTest)

# Test data beside the project: skipped with a printed reason when absent.
set(DEIXIS_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data)

# Libraries every test executable links.
set(DEIXIS_TEST_LIBS deixis_core deixis_anim deixis_ecs deixis_asset deixis_plugin_host)
foreach(optional_lib deixis_gesture deixis_render deixis_vest deixis_demo)
  if(TARGET ${optional_lib})
    list(APPEND DEIXIS_TEST_LIBS ${optional_lib})
  endif()
endforeach()

add_library(deixis_test_support INTERFACE)
target_include_directories(deixis_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(deixis_test_support INTERFACE
  DEIXIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DEIXIS_SHARED_DATA_DIR="${DEIXIS_SHARED_DATA_DIR}"
  DEIXIS_BIN_DIR="${DEIXIS_BIN_DIR}"
  DEIXIS_PLUGIN_DIR="${DEIXIS_PLUGIN_DIR}"
  DEIXIS_SHADER_DIR="${DEIXIS_SHADER_DIR}"
  DEIXIS_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")

# deixis_add_test_folder(NAME [LIBS ...]): one GoogleTest executable from tests/NAME/*_test.cpp.
function(deixis_add_test_folder name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name}_tests ${sources})
  target_link_libraries(${name}_tests PRIVATE ${DEIXIS_TEST_LIBS} ${T_LIBS} deixis_test_support GTest::gtest_main GTest::gmock)
  gtest_discover_tests(${name}_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")
endfunction()

# A folder with its own CMakeLists.txt (fixtures, extra targets) is added as is;
# any other folder becomes one test executable.
file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(name ${dir} NAME)
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  elseif(NOT name STREQUAL "golden" AND NOT name STREQUAL "data")
    deixis_add_test_folder(${name})
  endif()
endforeach()
