// tinygltf's implementation, compiled here from Debian's header (libtinygltf-dev) with
// our options (tinygltf_config.h), so that its library is not linked and the fuzz
// build instruments it.
#define TINYGLTF_IMPLEMENTATION
#include "host/scene/tinygltf_config.h"
