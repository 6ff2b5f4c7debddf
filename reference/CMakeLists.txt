# The Embree reference path tracer, the probe-grid baseline and the accuracy-report helpers.
find_package(embree 3 REQUIRED)
file(GLOB REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelgi_reference STATIC ${REFERENCE_SOURCES})
target_link_libraries(skelgi_reference PUBLIC skelgi_scene skelgi_util glm::glm
  PRIVATE embree fmt::fmt skelgi_warnings)
