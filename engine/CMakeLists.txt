# Scene loading (no Vulkan): used by the skeleton job, the renderer and the reference tracer.
add_subdirectory(scene)
# The asynchronous skeleton job (no Vulkan): grid -> skeleton -> light tables on a worker thread.
add_subdirectory(job)
# Vulkan and the real-time side.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/vk/CMakeLists.txt)
  add_subdirectory(vk)
endif()
