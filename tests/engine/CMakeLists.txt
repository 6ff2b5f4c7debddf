# Engine tests: Vulkan context, renderer, golden images. Every test runs with validation on and fails on
# any validation error or synchronization hazard.
if(NOT TARGET skelgi_engine)
  return()
endif()
file(GLOB ENGINE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(skelgi_engine_tests ${ENGINE_TEST_SOURCES})
target_link_libraries(skelgi_engine_tests PRIVATE skelgi_engine stb nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main skelgi_warnings)
target_compile_definitions(skelgi_engine_tests PRIVATE
  SKELGI_GOLDEN_DIR="${CMAKE_SOURCE_DIR}/assets/golden"
  SKELGI_GOLDEN_JSON="${CMAKE_CURRENT_SOURCE_DIR}/golden.json"
  SKELGI_TEST_OUT="${CMAKE_BINARY_DIR}/test-out/engine"
  SKELGI_SHARED_SCENES="${SKELGI_SHARED_SCENES}")
target_compile_options(skelgi_engine_tests PRIVATE -Wno-missing-field-initializers)  # see engine/vk/CMakeLists.txt
# Vulkan's window-system code wants a private XDG_RUNTIME_DIR; give the tests one inside the build folder.
set(SKELGI_TEST_XDG ${CMAKE_BINARY_DIR}/xdg-runtime)
file(MAKE_DIRECTORY ${SKELGI_TEST_XDG})
file(CHMOD ${SKELGI_TEST_XDG} DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
gtest_discover_tests(skelgi_engine_tests
  PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=${SKELGI_TEST_XDG}" TIMEOUT 300
  DISCOVERY_TIMEOUT 60)
