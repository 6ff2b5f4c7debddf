# From a loaded Scene to per-node light (docs/method.md steps 1-8 in one sequence, engine/pipeline/pipeline.h),
# the asynchronous SkeletonJob that keeps it current, and per-point estimates. No Vulkan.
file(GLOB PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelgi_pipeline STATIC ${PIPELINE_SOURCES})
target_link_libraries(skelgi_pipeline PUBLIC skelgi_scene skelgi_skeleton skelgi_util Threads::Threads
  PRIVATE fmt::fmt skelgi_warnings)
