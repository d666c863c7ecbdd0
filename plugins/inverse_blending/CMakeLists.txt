# inverse_blending: the algorithm as a static library (deixis_inverse_blending, used by the
# plugin module and by the tests that exercise it directly) and the plugin module that
# registers the operations "blend.inverse" and "blend.loo". The deixis executable never links
# the library: it calls the operations through the plugin host (engine/ops). The arm IK is the
# operation "ik.arm" of the ik plugin, found at call time: the library has no solver of its own.
add_library(deixis_inverse_blending STATIC
  src/blending.cpp src/pointing.cpp src/fade.cpp src/solver.cpp src/weights.cpp src/loo.cpp src/turn.cpp src/step.cpp src/gaze.cpp)
target_include_directories(deixis_inverse_blending PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(deixis_inverse_blending PUBLIC deixis_anim deixis_core)

deixis_add_plugin(inverse_blending SOURCES src/plugin.cpp LIBS deixis_inverse_blending)
# Keep the static libraries' symbols inside the module (only dx_plugin_negotiate is exported).
target_link_options(inverse_blending PRIVATE -Wl,--exclude-libs,ALL)
