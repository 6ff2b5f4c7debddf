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
