// tinygltf as we build it: its options must be the same in every file that includes
// it (they change what its inline code calls). No image decoding or external image
// loading: we read no textures, only warn about them.
#pragma once

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>
