# libFuzzer targets, one per scene loader; built only with -DSKELGI_FUZZ=ON and clang (the `fuzz` preset), see
# docs/robustness.md. tests/fuzz/run_fuzz.sh builds and runs them all (tools/test.sh does, 10 s each):
#   bash tests/fuzz/run_fuzz.sh 60            # or by hand, after cmake --preset fuzz:
#   cmake --build build/fuzz --target fuzz_obj && build/fuzz/bin/fuzz_obj -max_total_time=60 CORPUS_DIR
if(NOT SKELGI_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SKELGI_FUZZ=ON needs clang (CC=clang CXX=clang++)")
endif()
foreach(format obj gltf glb json)
  add_executable(fuzz_${format} fuzz_loader.cpp)
  target_link_libraries(fuzz_${format} PRIVATE skelgi_scene skelgi_warnings)
  target_compile_options(fuzz_${format} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${format} PRIVATE SKELGI_FUZZ_EXT=".${format}"
                             SKELGI_FUZZ_SEEDS="${CMAKE_SOURCE_DIR}/tests/corpus/seeds")
endforeach()
