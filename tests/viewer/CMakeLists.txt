# The walkthrough: the replay format, and `skelgi view --script` replays under a private
# Xvfb (started by the tests on a display number it picks itself, stopped also on failure; the window tests
# skip, saying why, only when Xvfb is not installed).
if(NOT TARGET skelgi OR NOT TARGET skelgi_engine OR NOT TARGET skelgi_reference)
  return()
endif()
add_executable(viewer_tests replay_parse_test.cpp replay_run_test.cpp reference_test.cpp)
target_link_libraries(viewer_tests PRIVATE skelgi_walkthrough fmt::fmt GTest::gtest GTest::gtest_main skelgi_warnings)
target_compile_definitions(viewer_tests PRIVATE
  SKELGI_BIN="$<TARGET_FILE:skelgi>"
  SKELGI_REPLAY_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  SKELGI_SHARED_SCENES="${SKELGI_SHARED_SCENES}"
  SKELGI_TEST_OUT="${CMAKE_BINARY_DIR}/test-out/viewer")
add_dependencies(viewer_tests skelgi)
set(viewer_xdg ${CMAKE_BINARY_DIR}/xdg-runtime-viewer)
file(MAKE_DIRECTORY ${viewer_xdg})
file(CHMOD ${viewer_xdg} DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
# Label `tsan`: the walkthrough runs the job beside its render loop, so these run under ThreadSanitizer too.
set(viewer_properties ENVIRONMENT "XDG_RUNTIME_DIR=${viewer_xdg}" TIMEOUT 300 LABELS tsan)
if(SKELGI_VULKAN_TEST_ENV)
  # An ENVIRONMENT_MODIFICATION (see tests/CMakeLists.txt): appended to the preset's ASAN_OPTIONS.
  list(APPEND viewer_properties ENVIRONMENT_MODIFICATION "${SKELGI_VULKAN_TEST_ENV}")
endif()
gtest_discover_tests(viewer_tests PROPERTIES ${viewer_properties} DISCOVERY_TIMEOUT 60)
