# Light tables and heuristics on hand-built skeletons: compiled from their own sources so they test this
# module alone, whatever state the rest of skeleton/ is in.
add_executable(lights_tests
  visibility_test.cpp light_table_test.cpp heuristics_test.cpp stability_test.cpp dynamic_test.cpp
  ${CMAKE_SOURCE_DIR}/skeleton/light_table.cpp ${CMAKE_SOURCE_DIR}/skeleton/heuristics.cpp
  ${CMAKE_SOURCE_DIR}/skeleton/visibility.cpp ${CMAKE_SOURCE_DIR}/skeleton/reflectivity.cpp
  ${CMAKE_SOURCE_DIR}/skeleton/heuristics_lights.cpp)
target_include_directories(lights_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(lights_tests PRIVATE glm::glm GTest::gtest_main skelgi_warnings)
gtest_discover_tests(lights_tests)

# The same on real scenes through the skeleton builder and the point queries of tools/skelgi.
add_executable(lights_scene_tests scene_test.cpp
  ${CMAKE_SOURCE_DIR}/tools/skelgi/estimate_points.cpp ${CMAKE_SOURCE_DIR}/tools/skelgi/scene_lights.cpp)
target_include_directories(lights_scene_tests PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tools/skelgi)
target_link_libraries(lights_scene_tests PRIVATE skelgi_scene skelgi_skeleton GTest::gtest_main skelgi_warnings)
target_compile_definitions(lights_scene_tests PRIVATE SKELGI_SHARED_SCENES="${SKELGI_SHARED_SCENES}"
  SKELGI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(lights_scene_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
