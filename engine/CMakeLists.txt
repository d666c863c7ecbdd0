# Engine modules. Each folder is one module and one static library; its public headers sit
# in the folder and are included as "deixis/<module>/<file>.hpp" through the include/ shim.
add_subdirectory(core)
add_subdirectory(ecs)
add_subdirectory(anim)
add_subdirectory(asset)
add_subdirectory(plugin)
add_subdirectory(device)
foreach(optional_module gesture render)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${optional_module}/CMakeLists.txt)
    add_subdirectory(${optional_module})
  endif()
endforeach()
add_subdirectory(ops)  # host-side clients of the plugins' operations (needs gesture)
# The live runtime needs the renderer and the device module.
if(TARGET deixis_render)
  add_subdirectory(runtime)
endif()
add_subdirectory(app)
