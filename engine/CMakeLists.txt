# The scene model and its loaders (no Vulkan).
add_subdirectory(scene)
# Scene -> grid -> skeleton -> light tables -> node values, the asynchronous job, point estimates (no Vulkan).
add_subdirectory(pipeline)
# Vulkan and the real-time side.
add_subdirectory(vk)
