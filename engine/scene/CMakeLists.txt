file(GLOB SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelgi_scene STATIC ${SCENE_SOURCES})
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)
target_link_libraries(skelgi_scene PUBLIC skelgi_skeleton skelgi_util glm::glm
  PRIVATE skelgi_warnings nlohmann_json::nlohmann_json fmt::fmt tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF stb)
target_compile_definitions(skelgi_scene PRIVATE SKELGI_DEFAULT_SHARED_SCENES="${SKELGI_SHARED_SCENES}")
option(SKELGI_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(SKELGI_FUZZ)
  # Coverage instrumentation for the code under test; the fuzz targets link the fuzzer itself.
  target_compile_options(skelgi_scene PRIVATE -fsanitize=fuzzer-no-link)
endif()
