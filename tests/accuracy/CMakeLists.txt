# Per-pixel accuracy as the renderer shows it, bounded by the recorded figures (pixel_bounds.json, the
# same as docs/accuracy.md): fails when a method gets more than 10 % worse, or lights a sealed room.
if(NOT TARGET skelgi)
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME accuracy.per_pixel
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/pixel_accuracy_test.py $<TARGET_FILE:skelgi>
                 ${CMAKE_CURRENT_SOURCE_DIR}/pixel_bounds.json ${CMAKE_BINARY_DIR}/pixel-reference
                 ${CMAKE_BINARY_DIR}/test-out/accuracy)
set_tests_properties(accuracy.per_pixel PROPERTIES TIMEOUT 900
                     ENVIRONMENT "XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime")
skelgi_vulkan_tests(accuracy.per_pixel)

# A door edit's skeleton (the collapse replayed away from the door) lights every camera's pixels within 5 %
# of a whole build's.
add_test(NAME accuracy.door_edit
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/edit_accuracy_test.py $<TARGET_FILE:skelgi>
                 ${CMAKE_BINARY_DIR}/pixel-reference)
set_tests_properties(accuracy.door_edit PROPERTIES TIMEOUT 900
                     ENVIRONMENT "XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime")
skelgi_vulkan_tests(accuracy.door_edit)
