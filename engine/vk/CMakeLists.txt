# Vulkan and the real-time side: context, resources, the deferred renderer, the window presenter.
find_package(Vulkan REQUIRED)
find_package(glfw3 REQUIRED)
file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelgi_engine STATIC ${ENGINE_SOURCES})
target_link_libraries(skelgi_engine PUBLIC skelgi_scene skelgi_pipeline Vulkan::Vulkan glfw PRIVATE stb skelgi_warnings)
# The engine loads its SPIR-V at run time: whoever links it needs the shaders built.
add_dependencies(skelgi_engine skelgi_shaders)
# Vulkan structs are written `VkFooInfo info{VK_STRUCTURE_TYPE_FOO_INFO};`: the language zero-initialises the
# other members, which is exactly what Vulkan wants, so this -Wextra warning only adds noise here.
target_compile_options(skelgi_engine PRIVATE -Wno-missing-field-initializers)
# The viewer's Dear ImGui layer (ui_layer.cpp): Debian's libimgui-dev ships the core and its GLFW and Vulkan
# backends in one static library; public so that viewer apps can make ImGui calls in ViewerApp::ui.
find_path(IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui REQUIRED)
find_library(IMGUI_LIBRARY imgui REQUIRED)
target_include_directories(skelgi_engine PUBLIC ${IMGUI_INCLUDE_DIR})
target_link_libraries(skelgi_engine PUBLIC ${IMGUI_LIBRARY})
