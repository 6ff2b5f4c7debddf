# Hostile-input corpus: every case must be rejected by `skelgi info` with exit code 1 and one
# error line naming the file, within 2 s and 1 GB. The seeds the cases were made from must load, and so
# must the valid files in valid/ (with the warning valid.json names).
# Regenerate the files with tools/make_corpus.py.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(CORPUS_RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/expect_reject.py)
set(CORPUS_LIMITS)
if(SKELGI_SANITIZE)
  # Sanitizers reserve terabytes of address space and run several times slower.
  set(CORPUS_LIMITS --no-address-limit --time-limit 20)
endif()

add_test(NAME corpus_seeds_load
  COMMAND Python3::Interpreter ${CORPUS_RUNNER} $<TARGET_FILE:skelgi> --accept ${CORPUS_LIMITS}
          ${CMAKE_CURRENT_SOURCE_DIR}/seeds/quad.obj ${CMAKE_CURRENT_SOURCE_DIR}/seeds/quad.gltf
          ${CMAKE_CURRENT_SOURCE_DIR}/seeds/quad_external.gltf ${CMAKE_CURRENT_SOURCE_DIR}/seeds/quad.glb
          ${CMAKE_CURRENT_SOURCE_DIR}/seeds/scene.json)
# Valid files with parts the loader does not support (an image missing, remote or undecodable, a texture only
# in an extension's format, an unused buffer without uri): each loads, and says what it dropped in a warning.
add_test(NAME corpus_valid_load_with_warning
  COMMAND Python3::Interpreter ${CORPUS_RUNNER} $<TARGET_FILE:skelgi> --accept ${CORPUS_LIMITS}
          --manifest ${CMAKE_CURRENT_SOURCE_DIR}/valid/valid.json ${CMAKE_CURRENT_SOURCE_DIR}/valid)
add_test(NAME corpus_rejected_cleanly
  COMMAND Python3::Interpreter ${CORPUS_RUNNER} $<TARGET_FILE:skelgi> ${CORPUS_LIMITS}
          --manifest ${CMAKE_CURRENT_SOURCE_DIR}/manifest.json ${CMAKE_CURRENT_SOURCE_DIR}/cases)
set_tests_properties(corpus_rejected_cleanly PROPERTIES TIMEOUT 600)

# `skelgi info` on the command line: good scenes print a summary, bad input exits 1 with one line.
foreach(spec builtin:cornell builtin:two-rooms builtin:two-rooms?door=closed builtin:corridor)
  string(REGEX REPLACE "[^a-z0-9]+" "_" name "${spec}")
  add_test(NAME info_${name} COMMAND $<TARGET_FILE:skelgi> info ${spec})
  set_tests_properties(info_${name} PROPERTIES PASS_REGULAR_EXPRESSION "triangles +[1-9][0-9]*.*lights +1")
endforeach()
add_test(NAME info_json COMMAND $<TARGET_FILE:skelgi> info --json builtin:cornell)
set_tests_properties(info_json PROPERTIES PASS_REGULAR_EXPRESSION "\"triangles\": 96")
if(EXISTS ${SKELGI_SHARED_SCENES}/corridor/corridor.obj)
  foreach(scene corridor veach-door)
    add_test(NAME info_scene_${scene} COMMAND $<TARGET_FILE:skelgi> info ${CMAKE_SOURCE_DIR}/tests/scenes/${scene}.json
                                             --shared-root ${SKELGI_SHARED_SCENES})
    set_tests_properties(info_scene_${scene} PROPERTIES PASS_REGULAR_EXPRESSION "area")
  endforeach()
else()
  message(STATUS "shared scenes not found at ${SKELGI_SHARED_SCENES}: the JSON scene info tests are skipped")
endif()
add_test(NAME info_bad_input
  COMMAND Python3::Interpreter ${CORPUS_RUNNER} $<TARGET_FILE:skelgi> ${CORPUS_LIMITS}
          /nonexistent/scene.gltf builtin:nowhere builtin:two-rooms?door=ajar ${CMAKE_CURRENT_SOURCE_DIR}/manifest.json
          ${CMAKE_CURRENT_SOURCE_DIR}/cases/gltf_buffer_uri_1.gltf ${CMAKE_CURRENT_SOURCE_DIR}/cases/obj_index_range_2.obj)
add_test(NAME info_outside_path_needs_flag
  COMMAND $<TARGET_FILE:skelgi> info --allow-outside-paths ${CMAKE_CURRENT_SOURCE_DIR}/cases/obj_mtllib_escape_0.obj)
# With the flag the missing ../x.mtl is only a missing MTL (default albedo), so the scene loads.
set_tests_properties(info_outside_path_needs_flag PROPERTIES PASS_REGULAR_EXPRESSION "triangles +1")

# Vulkan allocation failures, through `skelgi render`.
if(TARGET skelgi_engine)
  set(vk_env "XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime;S=$<TARGET_FILE:skelgi>;O=${CMAKE_BINARY_DIR}/test-out/corpus")
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/xdg-runtime)
  # Sizes the renderer refuses before it allocates: CLI11's range (exit 1), then its 2 GiB render-target check.
  add_test(NAME cli.render_huge_image_refused COMMAND sh -c [=[
    mkdir -p $O; m=$($S render builtin:cornell --out $O/huge.png --width 100000 --height 100000 2>&1); rc=$?; echo "$m"
    test $rc -eq 1 && echo "$m" | grep -q 'Value 100000 not in range 1 to 16384' || exit 1
    m=$($S render builtin:cornell --out $O/huge.png --width 16384 --height 16384 2>&1 >/dev/null); rc=$?; echo "$m"
    test $rc -eq 1 && test "$(echo "$m" | wc -l)" -eq 1 && echo "$m" | grep -q '^skelgi: error: image size 16384x16384: its render targets would need 17408 MiB, over the 2048 MiB limit$' && test ! -e $O/huge.png]=])
  set_tests_properties(cli.render_huge_image_refused PROPERTIES ENVIRONMENT "${vk_env}" TIMEOUT 120)
  skelgi_vulkan_tests(cli.render_huge_image_refused)
  # A real VK_ERROR_OUT_OF_DEVICE_MEMORY: a 5000x5000 frame passes that check (1.7 GB of targets), but under a
  # 1 GiB address-space limit lavapipe (device memory is host memory) cannot allocate it. The run must end with
  # one message naming the call, the result and what to do, and no uncaught exception or partial output.
  # Sanitizers reserve terabytes of address space, so the limit (and the test) is for plain builds only.
  if(SKELGI_SANITIZE)
    add_test(NAME cli.render_out_of_device_memory
             COMMAND sh -c "echo 'skipped: an address-space limit cannot run under a sanitizer (shadow memory)'; exit 77")
    set_tests_properties(cli.render_out_of_device_memory PROPERTIES SKIP_RETURN_CODE 77)
  else()
    add_test(NAME cli.render_out_of_device_memory COMMAND sh -c [=[
      mkdir -p $O; rm -f $O/oom.png; ulimit -v 1048576
      m=$($S render builtin:cornell --out $O/oom.png --width 5000 --height 5000 2>&1 >/dev/null); rc=$?; echo "$m"; echo "exit code $rc"
      test $rc -eq 1 && test "$(echo "$m" | wc -l)" -eq 1 && test ! -e $O/oom.png &&
        echo "$m" | grep -q '^skelgi: error: .*vkAllocateMemory.* failed: VK_ERROR_OUT_OF_DEVICE_MEMORY (out of GPU memory: try a smaller image']=])
    set_tests_properties(cli.render_out_of_device_memory PROPERTIES ENVIRONMENT "${vk_env}" TIMEOUT 120)
  endif()
endif()
