add_executable(reference_tests tracer_test.cpp accuracy_test.cpp stream_test.cpp irradiance_view_test.cpp
  raster_plot_test.cpp)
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
  FAIL_REGULAR_EXPRESSION "\"class\": \"unlit\""
  PASS_REGULAR_EXPRESSION "\"summary\".*\"backward\".*\"median_factor\".*\"p90_factor\".*\"upper_bound_fraction\": (0|1|0\\.[0-9]+|1\\.0)[,\n].*\"within_2x\".*\"probes\"")

# skelgi render --view reference: traced once, then read from the cache (the second run says "cache hit").
set(REF_VIEW_DIR ${CMAKE_CURRENT_BINARY_DIR}/render_reference_cli)
add_test(NAME render_reference_cli_cache
  COMMAND sh -c "rm -rf \"$1\" && \"$0\" render builtin:cornell --view reference --spp 2 --width 32 --height 24 --cache-dir \"$1/cache\" --out \"$1/a.png\" && \"$0\" render builtin:cornell --view reference --spp 2 --width 32 --height 24 --cache-dir \"$1/cache\" --out \"$1/b.png\" && cmp \"$1/a.png\" \"$1/b.png\" && echo same-image"
    ${SKELGI_BIN} ${REF_VIEW_DIR})
set_tests_properties(render_reference_cli_cache PROPERTIES TIMEOUT 120
  PASS_REGULAR_EXPRESSION "traced in [^\n]*\n[^\n]*cache hit in [^\n]*\nsame-image")
add_test(NAME render_reference_cli_bad_camera
  COMMAND sh -c "mkdir -p \"$1\"; \"$0\" render builtin:cornell --view reference --eye 0,1,0 --target 0,1,0 --out \"$1/c.png\"; echo \"exit=$?\""
    ${SKELGI_BIN} ${REF_VIEW_DIR})
set_tests_properties(render_reference_cli_bad_camera PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "skelgi: error: [^\n]*camera[^\n]*\nexit=1")
add_test(NAME render_reference_cli_spp_needs_reference
  COMMAND sh -c "mkdir -p \"$1\"; \"$0\" render builtin:cornell --view irradiance --spp 4 --out \"$1/d.png\"; echo \"exit=$?\""
    ${SKELGI_BIN} ${REF_VIEW_DIR})
set_tests_properties(render_reference_cli_spp_needs_reference PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "skelgi: error: --spp[^\n]*reference only\nexit=1")
