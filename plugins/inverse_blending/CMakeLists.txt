# inverse_blending: the algorithm as a static library (deixis_inverse_blending, used by the
# `deixis point` / `deixis eval` commands and the tests) and the plugin module that registers
# the operation "blend.inverse".
add_library(deixis_inverse_blending STATIC
  src/blending.cpp src/pointing.cpp src/arm_ik.cpp src/fade.cpp src/solver.cpp)
target_include_directories(deixis_inverse_blending PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(deixis_inverse_blending PUBLIC deixis_anim deixis_core)

deixis_add_plugin(inverse_blending SOURCES src/plugin.cpp LIBS deixis_inverse_blending)

# The deixis executable's point/eval commands use the library directly (the executable is
# defined before plugins/, so it can be linked from here without touching engine/app).
if(TARGET deixis)
  target_link_libraries(deixis PRIVATE deixis_inverse_blending)
  target_compile_definitions(deixis PRIVATE DEIXIS_HAVE_INVERSE_BLENDING=1)
endif()
