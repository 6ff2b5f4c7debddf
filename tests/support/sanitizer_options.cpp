// LeakSanitizer in the test binaries that create Vulkan contexts (skelgi_engine_tests, voxelizer_tests),
// under the asan preset.
//
// The Khronos validation layer keeps about 16 kB of state in ~55 allocations that it never frees, and the
// Vulkan loader unloads it at vkDestroyInstance, so LeakSanitizer sees those blocks after the library is
// gone and can only name their frames "<unknown module>" (no frame in skelgi code; checked with full
// stacks). Two steps keep leak checking on for everything else instead of switching it off:
//   1. the layer and the lavapipe driver are opened here once with RTLD_NODELETE, so they stay mapped
//      when the loader closes them and every frame keeps its module name;
//   2. one suppression drops leaks whose allocation stack passes through the validation layer; lavapipe is
//      not suppressed (it leaked nothing in the suite), nor is anything in skelgi, the loader or libc.
// Objects skelgi forgets to destroy are still caught: the validation layer reports them at
// vkDestroyDevice/vkDestroyInstance, and the tests fail on any validation message.
#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>

#include <initializer_list>

extern "C" const char* __lsan_default_suppressions() { return "leak:libVkLayer_khronos_validation.so\n"; }

namespace {
// dlopen by the names the loader uses (the layer manifest and the lavapipe ICD manifest); a library that
// is absent is left to fail in the tests themselves with its own message.
const bool vulkan_modules_pinned = [] {
    for (const char* name : {"libVkLayer_khronos_validation.so", "libvulkan_lvp.so"})
        dlopen(name, RTLD_NOW | RTLD_NODELETE);
    return true;
}();
}  // namespace
#endif
