# GPU voxelizer tests: GPU == CPU bit for bit (scenes, adversarial triangles, chunked paths) and
# watertightness. Validation is on in every test and any validation message fails it.
if(NOT TARGET skelgi_engine)
  return()
endif()
# Vulkan tools want a private runtime folder.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/xdg-runtime)
# sanitizer_options.cpp: under ASan, no leak check (Vulkan's unloaded modules), as for the engine tests.
add_executable(voxelizer_tests voxelizer_test.cpp watertight_test.cpp spirv_test.cpp)
target_link_libraries(voxelizer_tests PRIVATE skelgi_engine skelgi_pipeline skelgi_test_sanitizer_options GTest::gtest GTest::gtest_main skelgi_warnings)
target_compile_definitions(voxelizer_tests PRIVATE
  SKELGI_SHARED_SCENES="${SKELGI_SHARED_SCENES}"
  SKELGI_TEST_SCENES="${CMAKE_SOURCE_DIR}/tests/scenes")
target_compile_options(voxelizer_tests PRIVATE -Wno-missing-field-initializers)  # Vulkan struct style, see engine/vk
if(SKELGI_SANITIZE)
  # The watertightness test floods 512^3 grids in its own code: keep the libraries' -O1 for it (at the glue's
  # -O0 it took 35 s under ASan instead of 9).
  set_source_files_properties(watertight_test.cpp PROPERTIES COMPILE_OPTIONS -O1)
endif()
gtest_discover_tests(voxelizer_tests
  PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime" TIMEOUT 600
  DISCOVERY_TIMEOUT 60)
