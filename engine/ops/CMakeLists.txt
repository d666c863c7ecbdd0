# Host-side clients of the animation plugins' operations (blend.inverse, blend.loo,
# motion.mirror, motion.retarget): marshal dx::Skeleton / dx::Motion into the ABI's views and call
# PluginHost::invoke. Gesture clusters from the database are prepared here too. No plugin code.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(deixis_ops STATIC ${sources})
target_link_libraries(deixis_ops PUBLIC deixis_plugin_host deixis_gesture deixis_anim deixis_core
                      PRIVATE deixis_asset)  # asset: the character file of retarget.cpp
