cmake_minimum_required(VERSION 3.25)
project(skelgi LANGUAGES C CXX)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

set(SKELGI_SANITIZE "" CACHE STRING "Sanitizers: address (ASan+UBSan), thread (TSan) or empty")

# Warnings for our own targets only (third-party headers are included as SYSTEM).
add_library(skelgi_warnings INTERFACE)
target_compile_options(skelgi_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

if(SKELGI_SANITIZE STREQUAL "address")
  # UBSan without its null, alignment and object-size checks: those three instrument every memory access and
  # double the build's compile time, while ASan already reports a null or out-of-bounds access (as a SEGV or
  # a buffer overflow, with its stack) and x86-64 does not fault on misalignment (docs/robustness.md).
  set(SKELGI_UBSAN_SKIP -fno-sanitize=null,alignment,object-size)
  add_compile_options(-fsanitize=address,undefined ${SKELGI_UBSAN_SKIP} -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined ${SKELGI_UBSAN_SKIP})
elseif(SKELGI_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(SKELGI_SANITIZE)
  message(FATAL_ERROR "SKELGI_SANITIZE is '${SKELGI_SANITIZE}': expected address, thread or empty")
endif()

# Real scenes live beside the project; tests skip (visibly) when the folder is absent.
set(SKELGI_SHARED_SCENES "${CMAKE_SOURCE_DIR}/../shared/scenes" CACHE PATH "Folder with the shared test scenes")

find_package(glm REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)

# Layers, lowest first; each folder may include only from the folders before it (docs/ARCHITECTURE.md;
# tests/layering checks it).
add_subdirectory(util)        # skelgi_util: timing, threads, colour, atomic files, Result, the tunables
add_subdirectory(skeleton)    # skelgi_skeleton: the method (glm only)
add_subdirectory(engine)      # skelgi_scene, then skelgi_pipeline (no Vulkan) and skelgi_engine (Vulkan)
add_subdirectory(shaders)
add_subdirectory(reference)   # skelgi_reference: the Embree path tracer and accuracy statistics
add_subdirectory(icache)      # skelgi_icache: irradiance-cache placement
add_subdirectory(tools)       # skelgi_walkthrough and the skelgi binary, benchmarks, studies
add_subdirectory(tests)
