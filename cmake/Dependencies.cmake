# Every dependency comes from a Debian 12 package (see tools/setup.sh for the list).
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 QUIET)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(Vulkan REQUIRED)
find_package(glfw3 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)

# Debian ships tinygltf as a shared library built with stb; its header still needs stb's include path.
if(NOT TARGET deixis_tinygltf)
  add_library(deixis_tinygltf INTERFACE)
  target_link_libraries(deixis_tinygltf INTERFACE tinygltf)
  target_include_directories(deixis_tinygltf INTERFACE /usr/include/stb)
endif()

# Debian's libimgui-dev: one shared library that already holds the Vulkan and GLFW backends.
find_library(IMGUI_LIBRARY NAMES imgui REQUIRED)
add_library(deixis_imgui INTERFACE)
target_link_libraries(deixis_imgui INTERFACE ${IMGUI_LIBRARY})
target_include_directories(deixis_imgui INTERFACE /usr/include/imgui /usr/include/imgui/backends)

find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
