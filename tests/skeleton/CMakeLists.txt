file(GLOB SKELETON_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER SKELETON_TEST_SOURCES EXCLUDE REGEX "(scenes|edit)_test\\.cpp$")
add_executable(skeleton_tests ${SKELETON_TEST_SOURCES})
target_link_libraries(skeleton_tests PRIVATE skelgi_skeleton nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main skelgi_warnings)
gtest_discover_tests(skeleton_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Real scenes: needs the scene loader and the CLI's scene -> grid helper.
add_executable(skeleton_scene_tests scenes_test.cpp)
target_link_libraries(skeleton_scene_tests PRIVATE skelgi_pipeline fmt::fmt GTest::gtest GTest::gtest_main skelgi_warnings)
target_compile_definitions(skeleton_scene_tests PRIVATE SKELGI_SHARED_SCENES="${SKELGI_SHARED_SCENES}"
                           SKELGI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(skeleton_scene_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# Edits: built-in scenes through the scene loader and the CPU voxelizer.
add_executable(skeleton_edit_tests edit_test.cpp)
target_link_libraries(skeleton_edit_tests PRIVATE skelgi_pipeline GTest::gtest GTest::gtest_main skelgi_warnings)
gtest_discover_tests(skeleton_edit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
