add_executable(icache_tests icache_test.cpp)
target_link_libraries(icache_tests PRIVATE skelgi_icache GTest::gtest_main skelgi_warnings)
gtest_discover_tests(icache_tests PROPERTIES TIMEOUT 300)

# The command end to end, skeleton placement included, on a small view: it must run and report its budget.
add_test(NAME icache_cli_skeleton
  COMMAND skelgi icache builtin:two-rooms --records 40 --placement skeleton --width 40 --height 30
          --record-spp 32 --reference-spp 64 --json --force --out ${CMAKE_CURRENT_BINARY_DIR}/icache-cli.png)
set_tests_properties(icache_cli_skeleton PROPERTIES PASS_REGULAR_EXPRESSION "\"records\": 40" TIMEOUT 300)
add_test(NAME icache_cli_bad_placement
  COMMAND skelgi icache builtin:two-rooms --records 40 --placement nowhere --force
          --out ${CMAKE_CURRENT_BINARY_DIR}/icache-bad.png)
set_tests_properties(icache_cli_bad_placement PROPERTIES WILL_FAIL TRUE)
