# Engine tests: Vulkan context, renderer, golden images. Every test runs with validation on and fails on
# any validation error or synchronization hazard.
if(NOT TARGET skelgi_engine)
  return()
endif()
file(GLOB ENGINE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The skeleton-lit tests build a skeleton the way `skelgi render` does (tools/skelgi/skeleton_lighting.cpp)
# and compare with the CLI's point estimates (estimate_points.cpp);
# skelgi_job carries the scene -> grid and scene -> lights glue it calls.
add_executable(skelgi_engine_tests ${ENGINE_TEST_SOURCES})
target_link_libraries(skelgi_engine_tests PRIVATE skelgi_engine skelgi_pipeline skelgi_reference skelgi_test_sanitizer_options stb nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main skelgi_warnings)
target_compile_definitions(skelgi_engine_tests PRIVATE
  SKELGI_GOLDEN_DIR="${CMAKE_SOURCE_DIR}/assets/golden"
  SKELGI_GOLDEN_JSON="${CMAKE_CURRENT_SOURCE_DIR}/golden.json"
  SKELGI_TEST_OUT="${CMAKE_BINARY_DIR}/test-out/engine"
  SKELGI_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SKELGI_SHARED_SCENES="${SKELGI_SHARED_SCENES}")
target_compile_options(skelgi_engine_tests PRIVATE -Wno-missing-field-initializers)  # see engine/vk/CMakeLists.txt
# Vulkan's window-system code wants a private XDG_RUNTIME_DIR; give the tests one inside the build folder.
set(SKELGI_TEST_XDG ${CMAKE_BINARY_DIR}/xdg-runtime)
file(MAKE_DIRECTORY ${SKELGI_TEST_XDG})
file(CHMOD ${SKELGI_TEST_XDG} DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
gtest_discover_tests(skelgi_engine_tests
  PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=${SKELGI_TEST_XDG}" TIMEOUT 300
  DISCOVERY_TIMEOUT 60)

# The render and view commands end to end: outputs appear, bad input is one error line and exit code 1.
if(TARGET skelgi)
  set(cli_out ${CMAKE_BINARY_DIR}/test-out/engine/cli)
  function(skelgi_cli_test name script)
    add_test(NAME ${name} COMMAND sh -c "${script}")
    set(env "XDG_RUNTIME_DIR=${SKELGI_TEST_XDG};S=$<TARGET_FILE:skelgi>;O=${cli_out}")
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 120)
    if(SKELGI_SANITIZE STREQUAL "address")
      # Vulkan's unloaded modules (see sanitizer_options.cpp); appended so the preset's exitcode=86 stays.
      set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=string_append::detect_leaks=0")
    endif()
  endfunction()
  # expect_error CMD... EXPECTED: exit code 1 and a "skelgi: error: ...EXPECTED..." line on stderr.
  set(expect_error "expect_error() { e=\"$1\"; shift; m=$(\"$@\" 2>&1 >/dev/null); rc=$?; echo \"$m\"; test $rc -eq 1 && echo \"$m\" | grep -q \"^skelgi: error: .*$e\"; }")
  skelgi_cli_test(cli.render_writes_png_and_pfm
    "rm -rf $O/r && $S render builtin:cornell --out $O/r/c.png --pfm $O/r/c.pfm --width 48 --height 32 && test -s $O/r/c.png && test $(head -c 2 $O/r/c.pfm) = PF")
  skelgi_cli_test(cli.render_refuses_to_overwrite
    "${expect_error}; mkdir -p $O && touch $O/exists.png && expect_error 'exists; pass --force' $S render builtin:cornell --out $O/exists.png --width 8 --height 8")
  skelgi_cli_test(cli.render_bad_view
    "${expect_error}; expect_error 'unknown view' $S render builtin:cornell --out $O/v.png --view sideways")
  skelgi_cli_test(cli.render_bad_camera
    "${expect_error}; expect_error \"no camera named 'attic'\" $S render builtin:two-rooms --out $O/c.png --camera attic && expect_error 'expected three finite numbers' $S render builtin:cornell --out $O/c.png --eye 1,2,nan --target 0,0,0 && expect_error 'eye equals target' $S render builtin:cornell --out $O/c.png --eye 0,1,0 --target 0,1,0")
  skelgi_cli_test(cli.render_missing_scene
    "${expect_error}; expect_error 'no-such-scene.gltf' $S render $O/no-such-scene.gltf --out $O/m.png")
  # skelgi bench --frames: the frame_ms section and its five keys, with numbers (small and quick here).
  skelgi_cli_test(cli.bench_frames_reports_frame_ms
    "$S bench builtin:cornell --res 32 --runs 1 --frames 3 --width 64 --height 48 --json > $O/bench_frames.json && for k in direct_p50 final_p50 p99_idle p99_rebuild light_update_latency_ms; do grep -Eq \"\\\"$k\\\": [0-9]\" $O/bench_frames.json || { echo missing $k; exit 1; }; done")
  skelgi_cli_test(cli.view_headless_renders_default_views
    "rm -rf $O/view && $S view builtin:two-rooms --headless --out $O/view --width 48 --height 32 | grep -q 'total' && test $(ls $O/view/*.png | wc -l) -eq 12")
endif()
