# deixis_retarget: retargeting motions between skeletons by humanoid roles (C++ API, include
# "motion_retarget.hpp"), linked by the `retarget` plugin and by tests/retarget. The plugin
# exposes it as operation "motion.retarget" (docs/retargeting.md).
add_library(deixis_retarget STATIC motion_retarget.cpp)
target_include_directories(deixis_retarget PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deixis_retarget PUBLIC deixis_anim)  # anim: FK, humanoid bone chains

deixis_add_plugin(retarget SOURCES plugin.cpp LIBS deixis_retarget)
target_link_options(retarget PRIVATE -Wl,--exclude-libs,ALL)
