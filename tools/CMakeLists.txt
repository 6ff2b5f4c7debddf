# The top layer: the walkthrough app, the skelgi binary, benchmarks and studies.

# Under sanitizers this layer is compiled without optimisation: it is command-line and window glue around
# the libraries (which keep the preset's -O1, where the work is), and -O0 halves its instrumented compile time.
if(SKELGI_SANITIZE)
  add_compile_options(-O0)
endif()

# The walkthrough (skelgi view): an interactive app on the engine's viewer, driven by the SkeletonJob;
# a library so that its tests link it instead of compiling its sources.
file(GLOB WALKTHROUGH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/walkthrough/*.cpp)
add_library(skelgi_walkthrough STATIC ${WALKTHROUGH_SOURCES})
target_link_libraries(skelgi_walkthrough PUBLIC skelgi_engine skelgi_pipeline skelgi_reference
  PRIVATE fmt::fmt skelgi_warnings)

# The command line: main.cpp and one cmd_*.cpp per subcommand.
file(GLOB SKELGI_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/skelgi/*.cpp)
add_executable(skelgi ${SKELGI_CLI_SOURCES})
target_link_libraries(skelgi PRIVATE skelgi_walkthrough skelgi_icache skelgi_pipeline skelgi_engine skelgi_reference
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json skelgi_warnings)
# CLI11 and nlohmann/json are header-only and most of each subcommand's compile time: parse them once.
target_precompile_headers(skelgi PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/core.h>)
target_compile_definitions(skelgi PRIVATE SKELGI_DEFAULT_SHARED_SCENES="${SKELGI_SHARED_SCENES}")
