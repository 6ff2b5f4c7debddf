# The asynchronous skeleton job (docs/skeleton_job.md): no Vulkan. The scene -> grid and scene -> lights glue
# lives in tools/skelgi (the CLI compiles it too); it is compiled in here so the job needs nothing of the CLI.
# Linking both into one binary is safe: the archive's copies are only pulled in for symbols still undefined.
add_library(skelgi_job STATIC
  skeleton_job.cpp
  ${CMAKE_SOURCE_DIR}/tools/skelgi/scene_grid.cpp
  ${CMAKE_SOURCE_DIR}/tools/skelgi/scene_lights.cpp)
target_include_directories(skelgi_job PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(skelgi_job PUBLIC skelgi_scene skelgi_skeleton Threads::Threads PRIVATE fmt::fmt skelgi_warnings)
