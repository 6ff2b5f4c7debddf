# The region transport (engine/pipeline/transport.h) on built-in scenes, traced with the reference's Embree
# scene: energy in a closed box, a sealed room, the job's transport mode.
add_executable(transport_tests transport_test.cpp)
target_link_libraries(transport_tests PRIVATE skelgi_pipeline skelgi_reference GTest::gtest_main skelgi_warnings)
gtest_discover_tests(transport_tests PROPERTIES TIMEOUT 300)
