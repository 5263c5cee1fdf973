// Image files through the image-file module (image_io_abi.h says why it is loaded only
// when first needed), and the box filter.
#include "host/base/image.h"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "host/base/error.h"
#include "host/base/image_io_abi.h"

namespace rg {
namespace {

constexpr const char* kModule = "librastergi_image_io.so";

struct Module {
  decltype(&rg_image_io_write) write = nullptr;
  decltype(&rg_image_io_read) read = nullptr;
};

// Beside the running executable first (a build tree's or an installed copy's own), then
// where this build put it (tests and benchmarks run from folders below it).
Module load_module() {
  std::vector<std::string> tried;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  std::vector<std::string> paths;
  if (!ec) paths.push_back((exe.parent_path() / kModule).string());
#ifdef RASTERGI_IMAGE_IO_MODULE
  paths.push_back(RASTERGI_IMAGE_IO_MODULE);
#endif
  for (const std::string& path : paths) {
    if (!std::filesystem::exists(path)) {
      tried.push_back(path + " (not there)");
      continue;
    }
    void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      tried.push_back(path + " (" + dlerror() + ")");
      continue;
    }
    auto abi = reinterpret_cast<decltype(&rg_image_io_abi)>(dlsym(h, "rg_image_io_abi"));
    Module m;
    m.write = reinterpret_cast<decltype(&rg_image_io_write)>(dlsym(h, "rg_image_io_write"));
    m.read = reinterpret_cast<decltype(&rg_image_io_read)>(dlsym(h, "rg_image_io_read"));
    if (!abi || !m.write || !m.read || abi() != RG_IMAGE_IO_ABI) {
      tried.push_back(path + " (built for another version of rastergi)");
      dlclose(h);
      continue;
    }
    return m;  // kept loaded for the rest of the process
  }
  std::string list;
  for (const std::string& t : tried) list += "\n  " + t;
  throw Error(std::string("cannot load the image-file module ") + kModule + "; tried:" + list);
}

const Module& module() {
  static std::mutex mu;
  static std::optional<Module> m;
  std::lock_guard lock(mu);
  if (!m) m = load_module();  // a failure is thrown again at the next use
  return *m;
}

void write(const std::string& path, const Image& img, bool is_float, const void* data,
           const Metadata& meta) {
  std::vector<const char*> keys, values;
  for (const auto& [k, v] : meta) {
    keys.push_back(k.c_str());
    values.push_back(v.c_str());
  }
  char err[1024] = "";
  if (module().write(path.c_str(), img.width, img.height, is_float ? 1 : 0, data,
                     static_cast<int>(keys.size()), keys.data(), values.data(), err, sizeof err))
    throw Error(path + ": cannot write: " + err);
}

float srgb(float linear) {
  linear = std::clamp(linear, 0.0f, 1.0f);
  return linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

struct ReadTarget {
  Image* img;
  Metadata* meta;
};

}  // namespace

void write_exr(const std::string& path, const Image& img, const Metadata& meta) {
  write(path, img, true, img.rgb.data(), meta);
}

void write_png(const std::string& path, const Image& img, float exposure) {
  const float scale = std::exp2(exposure);
  std::vector<unsigned char> px(img.rgb.size());
  for (std::size_t i = 0; i < px.size(); ++i)
    px[i] = static_cast<unsigned char>(std::lround(255.0f * srgb(img.rgb[i] * scale)));
  write(path, img, false, px.data(), {});
}

Image read_image(const std::string& path, Metadata* meta) {
  if (!std::filesystem::exists(path)) throw Error(path + ": no such file");
  Image img;
  ReadTarget target{&img, meta};
  auto alloc = [](void* ctx, int w, int h) -> float* {
    Image& i = *static_cast<ReadTarget*>(ctx)->img;
    i = Image(w, h);
    return i.rgb.data();
  };
  auto add_meta = [](void* ctx, const char* key, const char* value) {
    (*static_cast<ReadTarget*>(ctx)->meta)[key] = value;
  };
  char err[1024] = "";
  if (module().read(path.c_str(), &target, alloc, meta ? +add_meta : nullptr, err, sizeof err))
    throw Error(path + ": cannot read image: " + err);
  return img;
}

Image downsample(const Image& img, int f) {
  if (f < 1 || img.width % f || img.height % f)
    throw Error("cannot box-filter " + std::to_string(img.width) + "x" +
                std::to_string(img.height) + " by " + std::to_string(f));
  Image out(img.width / f, img.height / f);
  const float w = 1.0f / static_cast<float>(f * f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c) {
        double s = 0.0;
        for (int j = 0; j < f; ++j)
          for (int i = 0; i < f; ++i) s += img.at(x * f + i, y * f + j)[c];
        out.at(x, y)[c] = static_cast<float>(s) * w;
      }
  return out;
}

}  // namespace rg
