# The bottom layer: small helpers every other layer shares. No glm, no scene, no Vulkan.
file(GLOB UTIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelgi_util STATIC ${UTIL_SOURCES})
target_include_directories(skelgi_util PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(skelgi_util PUBLIC Threads::Threads PRIVATE skelgi_warnings)
