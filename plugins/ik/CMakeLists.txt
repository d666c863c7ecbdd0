# deixis_ik: the analytical arm IK solver (C++ API, include "arm_ik.hpp"), linked by the `ik`
# plugin, by tests/ik and by inverse blending. The plugin exposes it as operation "ik.arm".
add_library(deixis_ik STATIC arm_ik.cpp)
target_include_directories(deixis_ik PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deixis_ik PUBLIC deixis_anim PRIVATE nlohmann_json::nlohmann_json)

deixis_add_plugin(ik SOURCES plugin.cpp LIBS deixis_ik)
# Keep the static libraries' symbols inside the module (only dx_plugin_negotiate is exported).
target_link_options(ik PRIVATE -Wl,--exclude-libs,ALL)
