// Output folders, text files and term images.
#include "host/base/output.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "host/base/error.h"

namespace rg {

void make_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create output folder: " + ec.message());
}

void check_output_dir(const std::string& dir) {
  make_output_dir(dir);
  const std::filesystem::path probe = std::filesystem::path(dir) / ".rastergi-write-test";
  std::ofstream f(probe, std::ios::binary);
  const int err = errno;
  if (!f) throw Error(dir + ": cannot write into the output folder: " + std::strerror(err));
  f.close();
  std::error_code ec;
  std::filesystem::remove(probe, ec);
}

void write_text(const std::string& path, const std::string& text) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) make_output_dir(p.parent_path().string());
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) throw Error(path + ": cannot write");
}

void write_terms(const std::string& dir, const TermImages& terms, const Image& total,
                 const Metadata& meta, float exposure) {
  make_output_dir(dir);
  for (int t = 0; t < RG_NUM_TERMS; ++t) {
    Metadata m = meta;
    m["term"] = kTermNames[t];
    write_exr(dir + "/" + kTermNames[t] + ".exr", terms[t], m);
  }
  Metadata m = meta;
  m["term"] = "total";
  write_exr(dir + "/total.exr", total, m);
  write_png(dir + "/total.png", total, exposure);
}

}  // namespace rg
