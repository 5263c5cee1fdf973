// Images and their files (host/base/image.h): the EXR round trip, file errors and the
// downsample.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "host/base/error.h"
#include "host/base/image.h"
#include "host/base/metrics.h"

namespace rg {
namespace {

TEST(Image, ExrRoundTripIsExactAndKeepsMetadata) {
  Image img(5, 3);
  for (std::size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = 0.001f * float(i * i) + 1e-7f;
  auto dir = std::filesystem::temp_directory_path() / "rastergi_image_test";
  std::filesystem::create_directories(dir);
  std::string path = (dir / "x.exr").string();
  write_exr(path, img, {{"spp", "42"}});
  Metadata meta;
  Image back = read_image(path, &meta);
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.height, 3);
  EXPECT_EQ(back.rgb, img.rgb);  // float EXR: bit exact
  EXPECT_EQ(meta["spp"], "42");
  write_png((dir / "x.png").string(), img);
  EXPECT_EQ(read_image((dir / "x.png").string()).width, 5);
  // No partial file is left behind.
  for (auto& f : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(f.path().filename().string().find(".partial"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// Errors from the image-file module come back as rg::Error naming the file.
TEST(Image, FileErrorsNameTheFile) {
  auto dir = std::filesystem::temp_directory_path() / "rastergi_image_errors";
  std::filesystem::create_directories(dir);
  const std::string junk = (dir / "junk.exr").string();
  std::FILE* f = std::fopen(junk.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("not an image", f);
  std::fclose(f);
  auto message = [](auto&& call) {
    try {
      call();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string unreadable = message([&] { read_image(junk); });
  EXPECT_EQ(unreadable.rfind(junk + ": cannot read image: ", 0), 0u) << unreadable;
  const std::string missing = (dir / "none" / "x.exr").string();
  const std::string unwritable = message([&] { write_exr(missing, Image(2, 2)); });
  EXPECT_EQ(unwritable.rfind(missing + ": cannot write: ", 0), 0u) << unwritable;
  std::filesystem::remove_all(dir);
}

TEST(Image, DownsampleAveragesBlocks) {
  Image img(4, 2);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 2; ++y) img.at(x, y)[0] = float(x + 4 * y);
  Image d = downsample(img, 2);
  EXPECT_EQ(d.width, 2);
  EXPECT_FLOAT_EQ(d.at(0, 0)[0], (0 + 1 + 4 + 5) / 4.0f);
  EXPECT_FLOAT_EQ(d.at(1, 0)[0], (2 + 3 + 6 + 7) / 4.0f);
  EXPECT_THROW(downsample(img, 3), Error);
}

}  // namespace
}  // namespace rg
