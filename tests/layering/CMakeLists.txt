# Every dependency points down (docs/ARCHITECTURE.md): includes from a higher layer, project headers not
# spelled from the repository root, and a source compiled into two targets all fail this test.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layering.includes
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/compile_commands.json)
