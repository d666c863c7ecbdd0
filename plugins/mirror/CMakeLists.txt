# deixis_mirror: mirroring motions to the other side (C++ API, include "motion_mirror.hpp"),
# linked by the `mirror` plugin, by tests/mirror and by inverse blending. The plugin exposes
# it as operation "motion.mirror".
add_library(deixis_mirror STATIC motion_mirror.cpp)
target_include_directories(deixis_mirror PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deixis_mirror PUBLIC deixis_anim PRIVATE Eigen3::Eigen)  # anim: humanoid roles

deixis_add_plugin(mirror SOURCES plugin.cpp LIBS deixis_mirror)
target_link_options(mirror PRIVATE -Wl,--exclude-libs,ALL)
