# Vulkan and the real-time side: context, resources, the deferred renderer, the window presenter.
find_package(Vulkan REQUIRED)
find_package(glfw3 REQUIRED)
file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelgi_engine STATIC ${ENGINE_SOURCES})
target_include_directories(skelgi_engine PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/engine)
target_link_libraries(skelgi_engine PUBLIC skelgi_scene Vulkan::Vulkan glfw PRIVATE stb skelgi_warnings)
# The engine loads its SPIR-V at run time: whoever links it needs the shaders built.
add_dependencies(skelgi_engine skelgi_shaders)
# Vulkan structs are written `VkFooInfo info{VK_STRUCTURE_TYPE_FOO_INFO};`: the language zero-initialises the
# other members, which is exactly what Vulkan wants, so this -Wextra warning only adds noise here.
target_compile_options(skelgi_engine PRIVATE -Wno-missing-field-initializers)
