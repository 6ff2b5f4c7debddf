# The Embree reference path tracer, the probe-grid baseline and the accuracy-report helpers.
find_package(embree 3 REQUIRED)
file(GLOB REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelgi_reference STATIC ${REFERENCE_SOURCES})
target_include_directories(skelgi_reference PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(skelgi_reference PUBLIC skelgi_scene glm::glm Threads::Threads
  PRIVATE embree fmt::fmt skelgi_warnings)
