# GLSL compiled at build time into <build>/bin/shaders/*.spv, found at run time relative to the executable.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
file(GLOB SHADER_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.vert ${CMAKE_CURRENT_SOURCE_DIR}/*.frag ${CMAKE_CURRENT_SOURCE_DIR}/*.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/*.geom)
set(SHADER_OUT_DIR ${CMAKE_BINARY_DIR}/bin/shaders)
set(SPV_FILES "")
foreach(src ${SHADER_SOURCES})
  get_filename_component(name ${src} NAME)
  set(spv ${SHADER_OUT_DIR}/${name}.spv)
  add_custom_command(
    OUTPUT ${spv}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${SHADER_OUT_DIR}
    COMMAND ${GLSLANG_VALIDATOR} --target-env vulkan1.3 -g0 -I${CMAKE_CURRENT_SOURCE_DIR} -I${CMAKE_SOURCE_DIR}
            --depfile ${spv}.d -o ${spv} ${src}
    DEPENDS ${src}
    DEPFILE ${spv}.d
    COMMENT "glslang ${name}"
    VERBATIM)
  list(APPEND SPV_FILES ${spv})
endforeach()
add_custom_target(skelgi_shaders ALL DEPENDS ${SPV_FILES})
