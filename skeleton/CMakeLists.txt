# The method, pure C++: no scene, no Vulkan, no windowing (docs/method.md steps 2-8).
file(GLOB SKELETON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelgi_skeleton STATIC ${SKELETON_SOURCES})
target_link_libraries(skelgi_skeleton PUBLIC skelgi_util glm::glm PRIVATE skelgi_warnings nlohmann_json::nlohmann_json)
# The build's hot loops (collapse, distance and opening maps, node map, void topology) at -O3 whatever the
# build type's level: measured on two-rooms at 128, the collapse alone takes about 15 % less CPU than at
# -O2 (docs/benchmarks.md). Output unchanged (integer arithmetic; the fingerprints pin it).
set_source_files_properties(
  ${CMAKE_CURRENT_SOURCE_DIR}/complex.cpp ${CMAKE_CURRENT_SOURCE_DIR}/distance.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/node_map.cpp ${CMAKE_CURRENT_SOURCE_DIR}/topology.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
