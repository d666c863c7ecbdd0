add_library(deixis_anim STATIC skeleton.cpp motion.cpp fk.cpp)
target_link_libraries(deixis_anim PUBLIC deixis_core)
