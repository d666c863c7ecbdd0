add_library(deixis_core STATIC error.cpp quat.cpp)
target_include_directories(deixis_core PUBLIC ${PROJECT_SOURCE_DIR}/engine/include)
target_link_libraries(deixis_core PUBLIC glm::glm fmt::fmt)
target_compile_definitions(deixis_core PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
