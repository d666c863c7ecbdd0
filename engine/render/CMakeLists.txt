# Vulkan renderer: offscreen and GLFW window targets, skinned glTF meshes, debug lines, ImGui.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(deixis_render STATIC ${sources})
# Debian's libimgui.a is built with FreeType font rendering.
pkg_check_modules(DEIXIS_FREETYPE REQUIRED IMPORTED_TARGET freetype2)
find_library(DEIXIS_STB_LIBRARY NAMES stb REQUIRED)
find_package(meshoptimizer REQUIRED)  # Debian libmeshoptimizer-dev: levels of detail, vertex cache order
target_include_directories(deixis_render PUBLIC /usr/include/stb)
target_link_libraries(deixis_render
  PUBLIC deixis_core deixis_anim deixis_asset Vulkan::Vulkan glfw deixis_imgui
  PRIVATE ${DEIXIS_STB_LIBRARY} PkgConfig::DEIXIS_FREETYPE meshoptimizer::meshoptimizer)
target_compile_definitions(deixis_render PRIVATE DEIXIS_DEFAULT_SHADER_DIR="${DEIXIS_SHADER_DIR}")
# Shaders are found at run time next to the binary; building the renderer builds them
# (deixis_shaders is defined later by shaders/CMakeLists.txt, which CMake allows here).
add_dependencies(deixis_render deixis_shaders)
