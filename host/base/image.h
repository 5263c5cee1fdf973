// Linear float RGB images and their files: EXR (float, zip-compressed, with metadata)
// and PNG (sRGB, 8-bit, with an exposure), through OpenImageIO in a module loaded on
// first use (image_io_abi.h).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace rg {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;  // row-major, top row first, 3 floats a pixel

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0.0f) {}
  float* at(int x, int y) { return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3; }
  const float* at(int x, int y) const {
    return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
  }
  std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }
};

using Metadata = std::map<std::string, std::string>;

// Both write to a temporary name and rename, so a file that exists is complete.
void write_exr(const std::string& path, const Image& img, const Metadata& meta = {});
void write_png(const std::string& path, const Image& img, float exposure = 0.0f);
// Reads the first three channels (a one-channel image is repeated).
Image read_image(const std::string& path, Metadata* meta = nullptr);

// Box-filters by an integer factor (a 256x256 reference to compare a 64x64 render).
Image downsample(const Image& img, int factor);

}  // namespace rg
