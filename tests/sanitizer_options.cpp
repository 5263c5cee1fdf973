// Default sanitizer options of the RASTERGI_SANITIZE build, linked into rastergi and
// rastergi_tests; ASAN_OPTIONS and UBSAN_OPTIONS in the environment still override
// them. Leak checking is off: the drivers (PoCL with its LLVM, Mesa's lavapipe) leak
// at exit, partly from code they have unloaded by then, which no LSan suppression can
// name. Every ASan and UBSan error still ends the process with a report.
extern "C" const char* __asan_default_options() {
  return "detect_leaks=0";
}
extern "C" const char* __ubsan_default_options() {
  return "print_stacktrace=1";
}
