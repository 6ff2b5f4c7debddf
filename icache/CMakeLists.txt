# The irradiance cache (Ward, Rubinstein and Clear 1988) and its three record placements (docs/icache.md).
add_library(skelgi_icache STATIC icache.cpp)
target_link_libraries(skelgi_icache PUBLIC skelgi_reference skelgi_scene skelgi_skeleton glm::glm
  PRIVATE fmt::fmt skelgi_warnings)
