file(GLOB SCENE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(scene_tests ${SCENE_TEST_SOURCES})
target_link_libraries(scene_tests PRIVATE skelgi_scene GTest::gtest_main fmt::fmt nlohmann_json::nlohmann_json stb skelgi_warnings)
target_compile_definitions(scene_tests PRIVATE
  SKELGI_SHARED_SCENES="${SKELGI_SHARED_SCENES}"
  SKELGI_TEST_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/../scenes")
gtest_discover_tests(scene_tests DISCOVERY_TIMEOUT 60)
