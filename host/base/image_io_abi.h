// The C interface of the image-file module (librastergi_image_io.so, from
// image_io_module.cpp), which holds everything that touches OpenImageIO. image.cpp loads
// it on the first read or write of an image file: OpenImageIO brings some 260 shared
// libraries, about 0.3 s of loading at every process start, which the many runs that
// never touch an image (refused input, --help, most tests) should not pay. Plain C types
// only, so the module and its loader cannot disagree on a layout.
#pragma once

#include <stddef.h>

extern "C" {

// Raised whenever a signature below changes; the loader refuses a module built otherwise.
#define RG_IMAGE_IO_ABI 1

// Every entry point returns 0 on success, or 1 with a message (no path prefix) written
// to err, NUL-terminated within err_size.

int rg_image_io_abi(void);

// Writes `path` (its extension picks the format) from width x height pixels of 3
// channels, float (is_float) or 8-bit, through a temporary name and a rename. EXR files
// are zip-compressed, without a time stamp, with the n_meta attributes "rastergi:key".
int rg_image_io_write(const char* path, int width, int height, int is_float, const void* data,
                      int n_meta, const char* const* keys, const char* const* values, char* err,
                      size_t err_size);

// Reads the first three channels of `path` as float (a one- or two-channel image repeats
// its last). alloc(ctx, width, height) returns room for width * height * 3 floats, or
// null to stop; meta(ctx, key, value) gets each "rastergi:" attribute without its prefix.
typedef float* (*rg_image_io_alloc)(void* ctx, int width, int height);
typedef void (*rg_image_io_meta)(void* ctx, const char* key, const char* value);
int rg_image_io_read(const char* path, void* ctx, rg_image_io_alloc alloc, rg_image_io_meta meta,
                     char* err, size_t err_size);
}
