add_executable(cli_tests points_csv_test.cpp ${CMAKE_SOURCE_DIR}/tools/skelgi/points_csv.cpp)
target_include_directories(cli_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(cli_tests PRIVATE skelgi_skeleton GTest::gtest_main skelgi_warnings)
gtest_discover_tests(cli_tests)
