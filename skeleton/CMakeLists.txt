# The method, pure C++: no scene, no Vulkan, no windowing (docs/method.md steps 2-8).
file(GLOB SKELETON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelgi_skeleton STATIC ${SKELETON_SOURCES})
target_link_libraries(skelgi_skeleton PUBLIC skelgi_util glm::glm PRIVATE skelgi_warnings nlohmann_json::nlohmann_json)
