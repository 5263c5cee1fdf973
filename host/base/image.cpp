// Image files through OpenImageIO.
#include "host/base/image.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "host/base/error.h"

namespace rg {
namespace {

void write(const std::string& path, const Image& img, OIIO::ImageSpec spec, const void* data,
           OIIO::TypeDesc type) {
  // The temporary keeps the real extension so OpenImageIO picks the right writer.
  std::filesystem::path p(path);
  std::string tmp =
      (p.parent_path() / ("." + p.stem().string() + ".partial" + p.extension().string())).string();
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw Error(path + ": cannot write: " + OIIO::geterror());
  if (!out->open(tmp, spec) || !out->write_image(type, data) || !out->close()) {
    std::string why = out->geterror();
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw Error(path + ": cannot write: " + why);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(path + ": cannot write: " + ec.message());
  (void)img;
}

float srgb(float linear) {
  linear = std::clamp(linear, 0.0f, 1.0f);
  return linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

}  // namespace

void write_exr(const std::string& path, const Image& img, const Metadata& meta) {
  OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::FLOAT);
  spec.attribute("compression", "zip");
  // OpenImageIO stamps the time of writing into an EXR unless DateTime is given; the
  // same image must give the same bytes (merged reference parts are checked that way).
  spec.attribute("DateTime", "");
  for (const auto& [k, v] : meta) spec.attribute("rastergi:" + k, v);
  write(path, img, spec, img.rgb.data(), OIIO::TypeDesc::FLOAT);
}

void write_png(const std::string& path, const Image& img, float exposure) {
  const float scale = std::exp2(exposure);
  std::vector<unsigned char> px(img.rgb.size());
  for (std::size_t i = 0; i < px.size(); ++i)
    px[i] = static_cast<unsigned char>(std::lround(255.0f * srgb(img.rgb[i] * scale)));
  OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
  write(path, img, spec, px.data(), OIIO::TypeDesc::UINT8);
}

Image read_image(const std::string& path, Metadata* meta) {
  if (!std::filesystem::exists(path)) throw Error(path + ": no such file");
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw Error(path + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  Image img(spec.width, spec.height);
  std::vector<float> all(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data()))
    throw Error(path + ": cannot read image: " + in->geterror());
  for (std::size_t i = 0; i < img.pixels(); ++i)
    for (int c = 0; c < 3; ++c)
      img.rgb[3 * i + c] = all[i * spec.nchannels + std::min(c, spec.nchannels - 1)];
  if (meta)
    for (const auto& a : spec.extra_attribs) {
      std::string name = a.name().string();
      if (name.rfind("rastergi:", 0) == 0) (*meta)[name.substr(9)] = a.get_string();
    }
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
