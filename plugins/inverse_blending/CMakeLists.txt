# inverse_blending: the algorithm as a static library (deixis_inverse_blending, used by the
# `deixis point` / `deixis eval` commands and the tests) and the plugin module that registers
# the operation "blend.inverse".
add_library(deixis_inverse_blending STATIC
  src/blending.cpp src/pointing.cpp src/arm_ik.cpp src/fade.cpp src/solver.cpp src/limited_ik.cpp src/loo.cpp)
target_include_directories(deixis_inverse_blending PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(deixis_inverse_blending PUBLIC deixis_anim deixis_core)
# The ik plugin's solver (joint limits) when its library exists; plugins/ik is configured
# before this folder (alphabetical order).
if(TARGET deixis_ik)
  target_link_libraries(deixis_inverse_blending PRIVATE deixis_ik)
  target_compile_definitions(deixis_inverse_blending PRIVATE DEIXIS_HAVE_IK=1)
endif()

deixis_add_plugin(inverse_blending SOURCES src/plugin.cpp LIBS deixis_inverse_blending)
# Keep the static libraries' symbols inside the module (only dx_plugin_negotiate is exported).
target_link_options(inverse_blending PRIVATE -Wl,--exclude-libs,ALL)

# The deixis executable's point/eval commands use the library directly (the executable is
# defined before plugins/, so it can be linked from here without touching engine/app).
if(TARGET deixis)
  target_link_libraries(deixis PRIVATE deixis_inverse_blending)
  target_compile_definitions(deixis PRIVATE DEIXIS_HAVE_INVERSE_BLENDING=1)
endif()

# deixis_blend_source: clusters from the gesture database (engine/gesture), mirrored with
# plugins/mirror when the other arm is asked for. Kept apart so the algorithm library itself
# depends on nothing but anim.
if(TARGET deixis_gesture)
  add_library(deixis_blend_source STATIC src/cluster_source.cpp)
  target_link_libraries(deixis_blend_source PUBLIC deixis_inverse_blending deixis_gesture)
  # plugins/mirror is configured after this folder: test for its folder, not its target.
  if(EXISTS ${PROJECT_SOURCE_DIR}/plugins/mirror/CMakeLists.txt)
    target_link_libraries(deixis_blend_source PRIVATE deixis_mirror)
    target_compile_definitions(deixis_blend_source PRIVATE DEIXIS_HAVE_MIRROR=1)
  endif()
  if(TARGET deixis)
    target_link_libraries(deixis PRIVATE deixis_blend_source)
  endif()
endif()
