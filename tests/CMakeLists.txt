# One folder of tests per module; each owns its CMakeLists.txt.

# Under AddressSanitizer, leak checking is off for every test that creates a Vulkan context (test binaries
# linking tests/support/sanitizer_options.cpp; `skelgi` runs that use Vulkan, marked with skelgi_vulkan_tests):
# the Vulkan loader unloads lavapipe and the validation layer at exit and LeakSanitizer reports their
# allocations from "<unknown module>". Leak checking stays on for every other (pure-CPU) test.
set(SKELGI_VULKAN_TEST_ENV)
if(SKELGI_SANITIZE STREQUAL "address")
  set(SKELGI_VULKAN_TEST_ENV "ASAN_OPTIONS=string_append::detect_leaks=0")
endif()
function(skelgi_vulkan_tests)
  if(SKELGI_VULKAN_TEST_ENV)
    # Appended, so the preset's ASAN_OPTIONS (exitcode=86) stay in force.
    set_property(TEST ${ARGN} APPEND PROPERTY ENVIRONMENT_MODIFICATION "${SKELGI_VULKAN_TEST_ENV}")
  endif()
endfunction()

# Under sanitizers the test programs' own code is compiled without optimisation: it is glue around the
# libraries (which keep the preset's -O1, where the work is), and -O0 halves its instrumented compile time.
if(SKELGI_SANITIZE)
  add_compile_options(-O0)
endif()

# Sanitizer options for the test binaries that create a Vulkan context (see sanitizer_options.cpp); an
# object library, so the one source is compiled once and linked into each.
add_library(skelgi_test_sanitizer_options OBJECT support/sanitizer_options.cpp)

file(GLOB TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
