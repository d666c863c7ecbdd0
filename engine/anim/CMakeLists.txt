add_library(deixis_anim STATIC skeleton.cpp motion.cpp fk.cpp humanoid.cpp motion_join.cpp)
target_link_libraries(deixis_anim PUBLIC deixis_core PRIVATE nlohmann_json::nlohmann_json)
