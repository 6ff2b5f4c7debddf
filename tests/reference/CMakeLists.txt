add_executable(reference_tests tracer_test.cpp accuracy_test.cpp stream_test.cpp)
target_link_libraries(reference_tests PRIVATE skelgi_reference GTest::gtest_main skelgi_warnings)
gtest_discover_tests(reference_tests PROPERTIES TIMEOUT 300)

# The commands end to end on a built-in scene: exit codes, one-line errors, the JSON keys others read.
set(SKELGI_BIN $<TARGET_FILE:skelgi>)
set(REF_POINTS ${CMAKE_CURRENT_SOURCE_DIR}/data/two_points.csv)
add_test(NAME reference_cli_json
  COMMAND ${SKELGI_BIN} reference builtin:two-rooms --points ${REF_POINTS} --spp 256 --json)
set_tests_properties(reference_cli_json PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "\"points\".*\"E\".*\"name\": \"under_lamp\".*\"stderr\"")
add_test(NAME reference_cli_missing_points
  COMMAND sh -c "\"$0\" reference builtin:two-rooms --points /nonexistent/points.csv; echo \"exit=$?\"" ${SKELGI_BIN})
set_tests_properties(reference_cli_missing_points PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "skelgi: error: [^\n]*nonexistent[^\n]*\nexit=1")
add_test(NAME reference_cli_bad_scene
  COMMAND sh -c "\"$0\" compare builtin:no-such-scene --sample 4; echo \"exit=$?\"" ${SKELGI_BIN})
set_tests_properties(reference_cli_bad_scene PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "skelgi: error: [^\n]*no-such-scene[^\n]*\nexit=1")
add_test(NAME compare_cli_json
  COMMAND ${SKELGI_BIN} compare builtin:two-rooms --sample 12 --res 32 --spp 512 --rel-error 0 --probe-rays 16 --json)
set_tests_properties(compare_cli_json PROPERTIES TIMEOUT 120
  PASS_REGULAR_EXPRESSION "\"summary\".*\"backward\".*\"median_factor\".*\"p90_factor\".*\"upper_bound_fraction\": (0|1|0\\.[0-9]+|1\\.0)[,\n].*\"within_2x\".*\"probes\"")
