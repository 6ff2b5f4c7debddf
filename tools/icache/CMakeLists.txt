# The irradiance cache of issue 8 (Ward, Rubinstein and Clear 1988) and its three record placements.
add_library(skelgi_icache STATIC icache.cpp)
target_include_directories(skelgi_icache PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(skelgi_icache PUBLIC skelgi_reference skelgi_scene skelgi_skeleton glm::glm
  PRIVATE fmt::fmt skelgi_warnings)
