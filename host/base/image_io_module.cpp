// The image-file module: reads and writes through OpenImageIO behind the C interface of
// image_io_abi.h. Built as librastergi_image_io.so, loaded by image.cpp when first needed;
// it is the only code that links OpenImageIO.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "host/base/image_io_abi.h"

namespace {

int fail(const std::string& why, char* err, size_t err_size) {
  if (err && err_size) {
    const size_t n = std::min(why.size(), err_size - 1);
    std::memcpy(err, why.data(), n);
    err[n] = '\0';
  }
  return 1;
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int rg_image_io_abi(void) {
  return RG_IMAGE_IO_ABI;
}

__attribute__((visibility("default"))) int rg_image_io_write(
    const char* path, int width, int height, int is_float, const void* data, int n_meta,
    const char* const* keys, const char* const* values, char* err, size_t err_size) {
  try {
    const OIIO::TypeDesc type = is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
    OIIO::ImageSpec spec(width, height, 3, type);
    if (is_float) {
      spec.attribute("compression", "zip");
      // OpenImageIO stamps the time of writing into an EXR unless DateTime is given; the
      // same image must give the same bytes (merged reference parts are checked that way).
      spec.attribute("DateTime", "");
      for (int i = 0; i < n_meta; ++i)
        spec.attribute(std::string("rastergi:") + keys[i], std::string(values[i]));
    }
    // The temporary keeps the real extension so OpenImageIO picks the right writer, and
    // a file that exists under the real name is complete.
    const std::filesystem::path p(path);
    const std::string tmp =
        (p.parent_path() / ("." + p.stem().string() + ".partial" + p.extension().string()))
            .string();
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return fail(OIIO::geterror(), err, err_size);
    if (!out->open(tmp, spec) || !out->write_image(type, data) || !out->close()) {
      const std::string why = out->geterror();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      return fail(why, err, err_size);
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) return fail(ec.message(), err, err_size);
    return 0;
  } catch (const std::exception& e) {
    return fail(e.what(), err, err_size);
  }
}

__attribute__((visibility("default"))) int rg_image_io_read(const char* path, void* ctx,
                                                            rg_image_io_alloc alloc,
                                                            rg_image_io_meta meta, char* err,
                                                            size_t err_size) {
  try {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return fail(OIIO::geterror(), err, err_size);
    const OIIO::ImageSpec& spec = in->spec();
    const int nc = spec.nchannels;
    if (nc < 1) return fail("the image has no channels", err, err_size);
    std::vector<float> all(static_cast<size_t>(spec.width) * spec.height * nc);
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, all.data()))
      return fail(in->geterror(), err, err_size);
    float* rgb = alloc(ctx, spec.width, spec.height);
    if (!rgb) return fail("no memory for the image", err, err_size);
    const size_t pixels = static_cast<size_t>(spec.width) * spec.height;
    for (size_t i = 0; i < pixels; ++i)
      for (int c = 0; c < 3; ++c) rgb[3 * i + c] = all[i * nc + std::min(c, nc - 1)];
    if (meta)
      for (const auto& a : spec.extra_attribs) {
        const std::string name = a.name().string();
        if (name.rfind("rastergi:", 0) == 0) meta(ctx, name.c_str() + 9, a.get_string().c_str());
      }
    return 0;
  } catch (const std::exception& e) {
    return fail(e.what(), err, err_size);
  }
}

}  // extern "C"
