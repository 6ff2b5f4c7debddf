# The method, pure C++: no Vulkan, no windowing.
file(GLOB SKELETON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelgi_skeleton STATIC ${SKELETON_SOURCES})
target_include_directories(skelgi_skeleton PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(skelgi_skeleton PUBLIC glm::glm Threads::Threads PRIVATE skelgi_warnings nlohmann_json::nlohmann_json)
set_target_properties(skelgi_skeleton PROPERTIES LINKER_LANGUAGE CXX)
