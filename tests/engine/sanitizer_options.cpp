// Under AddressSanitizer, leak checking is off for this test binary: the Vulkan loader unloads the
// validation layer and lavapipe at vkDestroyInstance, and LeakSanitizer then reports their still-reachable
// allocations from "<unknown module>" (about 580 kB in 2000 allocations per run, no frame in skelgi code,
// checked with a full stack dump). Memory errors and undefined behaviour are still reported.
#if defined(__SANITIZE_ADDRESS__)
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
#endif
