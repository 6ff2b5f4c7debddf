# The asynchronous skeleton job and determinism. Label `tsan`: the set to run under ThreadSanitizer
# (docs/skeleton_job.md has the command).
add_executable(job_tests skeleton_job_test.cpp determinism_test.cpp)
target_link_libraries(job_tests PRIVATE skelgi_pipeline GTest::gtest_main skelgi_warnings)
gtest_discover_tests(job_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS tsan)

# Not a test: rebuild time and light-move latency (docs/skeleton_job.md).
add_executable(job_bench job_bench.cpp)
target_link_libraries(job_bench PRIVATE skelgi_pipeline skelgi_warnings)
