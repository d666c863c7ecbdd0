# GLSL sources compiled to SPIR-V at build time; a shader error fails the build.
file(GLOB shader_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.vert ${CMAKE_CURRENT_SOURCE_DIR}/*.frag ${CMAKE_CURRENT_SOURCE_DIR}/*.comp)
file(GLOB shader_includes CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.glsl)  # #include'd by the stages
set(spirv_outputs)
foreach(source ${shader_sources})
  get_filename_component(file_name ${source} NAME)
  set(output ${DEIXIS_SHADER_DIR}/${file_name}.spv)
  add_custom_command(OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${DEIXIS_SHADER_DIR}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -o ${output} ${source}
    DEPENDS ${source} ${shader_includes} VERBATIM COMMENT "glslang ${file_name}")
  list(APPEND spirv_outputs ${output})
endforeach()
add_custom_target(deixis_shaders ALL DEPENDS ${spirv_outputs})
