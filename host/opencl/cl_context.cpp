// OpenCL device selection, program builds and buffers.
#include "host/opencl/cl_context.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "host/base/embedded_files.h"
#include "host/base/error.h"
#include "host/base/trace.h"
#include "host/opencl/cl_program_cache.h"

namespace rg {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string platform_string(cl_platform_id p, cl_platform_info what) {
  std::size_t n = 0;
  CL_CHECK(clGetPlatformInfo(p, what, 0, nullptr, &n));
  std::string s(n, '\0');
  CL_CHECK(clGetPlatformInfo(p, what, n, s.data(), nullptr));
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

std::string device_string(cl_device_id d, cl_device_info what) {
  std::size_t n = 0;
  CL_CHECK(clGetDeviceInfo(d, what, 0, nullptr, &n));
  std::string s(n, '\0');
  CL_CHECK(clGetDeviceInfo(d, what, n, s.data(), nullptr));
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

struct Found {
  ClDeviceInfo info;
  cl_device_id id;
};

std::vector<Found> enumerate() {
  cl_uint np = 0;
  cl_int err = clGetPlatformIDs(0, nullptr, &np);
  if (err == -1001 /* CL_PLATFORM_NOT_FOUND_KHR */ || (err == CL_SUCCESS && np == 0))
    throw Error("no OpenCL platform found: install pocl-opencl-icd (PoCL, OpenCL on the CPU)");
  CL_CHECK(err);
  std::vector<cl_platform_id> platforms(np);
  CL_CHECK(clGetPlatformIDs(np, platforms.data(), nullptr));
  std::vector<Found> out;
  for (cl_uint p = 0; p < np; ++p) {
    cl_uint nd = 0;
    err = clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, 0, nullptr, &nd);
    if (err == CL_DEVICE_NOT_FOUND || nd == 0) continue;
    CL_CHECK(err);
    std::vector<cl_device_id> devs(nd);
    CL_CHECK(clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, nd, devs.data(), nullptr));
    for (cl_uint d = 0; d < nd; ++d) {
      Found f;
      f.id = devs[d];
      f.info.platform = static_cast<int>(p);
      f.info.device = static_cast<int>(d);
      f.info.platform_name = platform_string(platforms[p], CL_PLATFORM_NAME);
      f.info.device_name = device_string(devs[d], CL_DEVICE_NAME);
      CL_CHECK(
          clGetDeviceInfo(devs[d], CL_DEVICE_TYPE, sizeof(cl_device_type), &f.info.type, nullptr));
      out.push_back(f);
    }
  }
  if (out.empty())
    throw Error("OpenCL platforms found but no device: install pocl-opencl-icd (PoCL)");
  return out;
}

std::string describe(const std::vector<Found>& all) {
  std::string s;
  for (const Found& f : all)
    s += "\n  " + std::to_string(f.info.platform) + ":" + std::to_string(f.info.device) + "  " +
         f.info.device_name + " (" + f.info.platform_name + ")";
  return s;
}

const Found& choose(const std::vector<Found>& all, const std::string& want) {
  if (want.empty()) {
    for (const Found& f : all)
      if (lower(f.info.platform_name).find("portable computing language") != std::string::npos &&
          (f.info.type & CL_DEVICE_TYPE_CPU))
        return f;
    for (const Found& f : all)
      if (f.info.type & CL_DEVICE_TYPE_CPU) return f;
    return all.front();
  }
  for (const Found& f : all)
    if (want == std::to_string(f.info.platform) + ":" + std::to_string(f.info.device)) return f;
  for (const Found& f : all)
    if (lower(f.info.device_name).find(lower(want)) != std::string::npos ||
        lower(f.info.platform_name).find(lower(want)) != std::string::npos)
      return f;
  throw Error("--cl-device '" + want + "' matches no OpenCL device; found:" + describe(all));
}

// FNV-1a over the embedded kernel sources: names the include folder, so a new build
// never sees an old build's headers and PoCL's program cache keeps hitting.
std::string kernels_hash() {
  std::uint64_t h = kFnv1aBasis;
  for (const EmbeddedFile& f : embedded_files()) {
    if (std::string_view(f.path).substr(0, 3) != "cl/") continue;
    h = fnv1a(f.path, std::strlen(f.path), h);
    h = fnv1a(f.data, f.size, h);
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string write_include_dir() {
  namespace fs = std::filesystem;
  const char* tmp = std::getenv("TMPDIR");
  fs::path dir = fs::path(tmp && *tmp ? tmp : "/tmp") / ("rastergi-cl-" + kernels_hash());
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create " + dir.string() + " for the OpenCL headers: " + ec.message());
  for (const EmbeddedFile& f : embedded_files()) {
    std::string_view p(f.path);
    if (p.substr(0, 3) != "cl/") continue;
    fs::path target = dir / std::string(p.substr(3));
    if (fs::exists(target, ec) && fs::file_size(target, ec) == f.size) continue;
    // So that a concurrent rastergi never reads half a header.
    const std::string why = write_file_replacing(target.string(), f.data, f.size);
    if (!why.empty()) throw Error("cannot write " + target.string() + ": " + why);
  }
  return dir.string();
}

}  // namespace

std::vector<ClDeviceInfo> list_cl_devices() {
  std::vector<ClDeviceInfo> out;
  for (const Found& f : enumerate()) out.push_back(f.info);
  return out;
}

ClContext::ClContext(const ClOptions& options) {
  std::vector<Found> all = enumerate();
  const Found& f = choose(all, options.device);
  info_ = f.info;
  device_ = f.id;
  queue_name_ = options.queue_name;
  cl_int err = CL_SUCCESS;
  context_ = ClContextHandle(clCreateContext(nullptr, 1, &device_, nullptr, nullptr, &err));
  CL_CHECK(err);
  queue_ = ClQueue(clCreateCommandQueue(context_.get(), device_, CL_QUEUE_PROFILING_ENABLE, &err));
  CL_CHECK(err);
  include_dir_ = write_include_dir();
  cache_folder_ = cl_cache_folder();
  // The headers' hash is in the options (the include folder's name), not here.
  cache_salt_ = info_.platform_name + "\n" + info_.device_name + "\n" +
                device_string(device_, CL_DEVICE_VERSION) + "\n" +
                device_string(device_, CL_DRIVER_VERSION);
}

ClProgram ClContext::build(const std::string& file, const std::string& options) const {
  return build_source(file, std::string(embedded_file("cl/" + file).text()), options);
}

ClProgram ClContext::build_source(const std::string& name, const std::string& source,
                                  const std::string& options) const {
  // The include folder's name carries the headers' hash, so the options name them too.
  const std::string opts = "-cl-std=CL1.2 -I " + include_dir_ + " " + options;
  const std::string cached = cache_folder_.empty()
                                 ? std::string()
                                 : cl_cache_file(cache_folder_, {cache_salt_, name, source, opts});
  if (!cached.empty())
    if (const auto bin = read_cl_binary(cached)) {
      const unsigned char* bytes = bin->data();
      const std::size_t len = bin->size();
      cl_int status = CL_SUCCESS, err = CL_SUCCESS;
      ClProgram prog(
          clCreateProgramWithBinary(context_.get(), 1, &device_, &len, &bytes, &status, &err));
      // A binary the driver refuses (another PoCL or LLVM) is built again from source.
      if (err == CL_SUCCESS && status == CL_SUCCESS &&
          clBuildProgram(prog.get(), 1, &device_, opts.c_str(), nullptr, nullptr) == CL_SUCCESS)
        return prog;
    }
  const char* src = source.c_str();
  std::size_t len = source.size();
  cl_int err = CL_SUCCESS;
  ClProgram prog(clCreateProgramWithSource(context_.get(), 1, &src, &len, &err));
  CL_CHECK(err);
  err = clBuildProgram(prog.get(), 1, &device_, opts.c_str(), nullptr, nullptr);
  if (err != CL_SUCCESS) {
    std::size_t n = 0;
    clGetProgramBuildInfo(prog.get(), device_, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
    std::string log(n, '\0');
    clGetProgramBuildInfo(prog.get(), device_, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    throw Error("cl/" + name + ": OpenCL kernel build failed (" + cl_error_name(err) + ") on " +
                info_.device_name + "; build log:\n" + log);
  }
  if (!cached.empty()) {
    std::size_t size = 0;
    CL_CHECK(clGetProgramInfo(prog.get(), CL_PROGRAM_BINARY_SIZES, sizeof size, &size, nullptr));
    if (size > 0) {
      std::vector<unsigned char> bin(size);
      unsigned char* out = bin.data();
      CL_CHECK(clGetProgramInfo(prog.get(), CL_PROGRAM_BINARIES, sizeof out, &out, nullptr));
      write_cl_binary(cached, bin);
    }
  }
  return prog;
}

ClMem ClContext::buffer(std::size_t bytes, cl_mem_flags flags, const void* host) const {
  cl_int err = CL_SUCCESS;
  ClMem m(clCreateBuffer(context_.get(), flags, bytes, const_cast<void*>(host), &err));
  if (err == CL_MEM_OBJECT_ALLOCATION_FAILURE || err == CL_OUT_OF_RESOURCES ||
      err == CL_OUT_OF_HOST_MEMORY || err == CL_INVALID_BUFFER_SIZE)
    throw Error("OpenCL device " + info_.device_name + " cannot allocate a buffer of " +
                std::to_string(bytes >> 20) + " MiB (" + cl_error_name(err) +
                "): the scene or setting is too large for it");
  CL_CHECK(err);
  return m;
}

void ClContext::read(const ClMem& m, void* dst, std::size_t bytes) const {
  CL_CHECK(clEnqueueReadBuffer(queue_.get(), m.get(), CL_TRUE, 0, bytes, dst, 0, nullptr, nullptr));
}

double ClContext::run(const ClKernel& k, std::size_t global, std::size_t offset) const {
  global = std::max<std::size_t>(global, 1);
  // With no local size PoCL picks a divisor of the global size, and compiles (about half
  // a second each) and caches a work-group function for every local size it picks: each
  // new image size or photon count paid it anew. A fixed local size for all but the
  // last global % local items, and 1 for those (at an offset: every kernel reads its
  // item from get_global_id alone), keeps it to a few functions a kernel, ever (PoCL
  // also keys them by whether there is an offset and by the grid's size class).
  std::size_t group = 0;
  CL_CHECK(clGetKernelWorkGroupInfo(k.get(), device_, CL_KERNEL_WORK_GROUP_SIZE, sizeof group,
                                    &group, nullptr));
  std::size_t local = kLocalSize;
  while (local > 1 && local > group) local /= 2;
  const std::size_t body = global / local * local, tail = global - body,
                    tail_offset = offset + body;
  cl_event first = nullptr, last = nullptr;
  const double submit_us = trace::now_us();
  if (body > 0) {
    CL_CHECK(clEnqueueNDRangeKernel(queue_.get(), k.get(), 1, offset ? &offset : nullptr, &body,
                                    &local, 0, nullptr, &first));
  }
  ClEvent first_event(first);
  if (tail > 0) {
    const std::size_t one = 1;
    CL_CHECK(clEnqueueNDRangeKernel(queue_.get(), k.get(), 1, &tail_offset, &tail, &one, 0, nullptr,
                                    &last));
  }
  ClEvent last_event(last);
  if (first == nullptr) first = last;
  if (last == nullptr) last = first;
  CL_CHECK(clWaitForEvents(1, &last));
  const double done_us = trace::now_us();
  cl_ulong t0 = 0, t1 = 0;
  CL_CHECK(clGetEventProfilingInfo(first, CL_PROFILING_COMMAND_START, sizeof t0, &t0, nullptr));
  CL_CHECK(clGetEventProfilingInfo(last, CL_PROFILING_COMMAND_END, sizeof t1, &t1, nullptr));
  const double seconds = static_cast<double>(t1 - t0) * 1e-9;
  if (trace::enabled()) {
    char name[256] = {};
    CL_CHECK(clGetKernelInfo(k.get(), CL_KERNEL_FUNCTION_NAME, sizeof name - 1, name, nullptr));
    trace::device_slice(trace::Kind::opencl, queue_name_, name, submit_us, done_us, seconds);
  }
  return seconds;
}

ClKernel make_kernel(const ClProgram& program, const char* name) {
  cl_int err = CL_SUCCESS;
  ClKernel k(clCreateKernel(program.get(), name, &err));
  CL_CHECK(err);
  return k;
}

}  // namespace rg
