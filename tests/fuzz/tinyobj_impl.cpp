// tinyobjloader's implementation, compiled into the fuzz target so that libFuzzer
// sees its branches and ASan/UBSan check it (the system library is not instrumented).
// Same configuration as Debian's libtinyobjloader (float real_t).
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
