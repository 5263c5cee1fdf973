// OpenCL bring-up: platform/device choice (PoCL's CPU device by default), one context
// and an in-order, profiling queue, RAII handles, buffers and program builds from the
// kernels embedded in the binary.
#pragma once

#include <CL/cl.h>

#include <string>
#include <utility>
#include <vector>

namespace rg {

// Owns one OpenCL object; `Release` is its clRelease* function.
template <class T, cl_int (*Release)(T)>
class ClHandle {
 public:
  ClHandle() = default;
  explicit ClHandle(T h) : h_(h) {}
  ClHandle(const ClHandle&) = delete;
  ClHandle& operator=(const ClHandle&) = delete;
  ClHandle(ClHandle&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
  ClHandle& operator=(ClHandle&& o) noexcept {
    if (this != &o) {
      reset();
      h_ = std::exchange(o.h_, nullptr);
    }
    return *this;
  }
  ~ClHandle() { reset(); }
  void reset() {
    if (h_) Release(h_);
    h_ = nullptr;
  }
  T get() const { return h_; }
  explicit operator bool() const { return h_ != nullptr; }

 private:
  T h_ = nullptr;
};

using ClContextHandle = ClHandle<cl_context, clReleaseContext>;
using ClQueue = ClHandle<cl_command_queue, clReleaseCommandQueue>;
using ClProgram = ClHandle<cl_program, clReleaseProgram>;
using ClKernel = ClHandle<cl_kernel, clReleaseKernel>;
using ClMem = ClHandle<cl_mem, clReleaseMemObject>;
using ClEvent = ClHandle<cl_event, clReleaseEvent>;

struct ClOptions {
  // "" picks PoCL's CPU device (else the first CPU device, else the first device);
  // otherwise "P:D" (platform and device index) or a case-insensitive substring of
  // the platform or device name.
  std::string device;
  std::string queue_name = "OpenCL queue";  // its track in a trace
};

struct ClDeviceInfo {
  int platform = 0, device = 0;
  std::string platform_name, device_name;
  cl_device_type type = 0;
};

std::vector<ClDeviceInfo> list_cl_devices();

class ClContext {
 public:
  explicit ClContext(const ClOptions& options = {});

  cl_context context() const { return context_.get(); }
  cl_command_queue queue() const { return queue_.get(); }
  cl_device_id device() const { return device_; }
  const ClDeviceInfo& info() const { return info_; }

  // Builds cl/<file> from the embedded kernels; #include resolves among them. The
  // binary is kept in cl_cache_folder() and loaded from there next time.
  // A failure throws with the file name and the compiler's build log.
  ClProgram build(const std::string& file, const std::string& options = {}) const;
  // Builds `source` as if it were the file `name` (tests use it for bad kernels).
  ClProgram build_source(const std::string& name, const std::string& source,
                         const std::string& options = {}) const;

  ClMem buffer(std::size_t bytes, cl_mem_flags flags, const void* host = nullptr) const;
  template <class T>
  ClMem upload(const std::vector<T>& v, cl_mem_flags flags = CL_MEM_READ_ONLY) const {
    // An empty array still needs a valid buffer to bind.
    return buffer(std::max<std::size_t>(v.size() * sizeof(T), sizeof(T)),
                  flags | (v.empty() ? 0 : CL_MEM_COPY_HOST_PTR), v.empty() ? nullptr : v.data());
  }
  void read(const ClMem& m, void* dst, std::size_t bytes) const;
  // Runs `k` over `global` work-items, waits, and returns the device's own time for it
  // in seconds (OpenCL profiling events). Work-groups of kLocalSize items (fewer where
  // the kernel allows fewer), the rest in groups of one (cl_context.cpp): a kernel may
  // rely on get_global_id(0) only. `offset`: the items are [offset, offset + global), so
  // a launch split in parts gives each item the id it has in one launch.
  double run(const ClKernel& k, std::size_t global, std::size_t offset = 0) const;
  static constexpr std::size_t kLocalSize = 64;

 private:
  ClDeviceInfo info_;
  cl_device_id device_ = nullptr;
  ClContextHandle context_;
  ClQueue queue_;
  std::string queue_name_;
  std::string include_dir_;   // the embedded cl/ files, written once for #include
  std::string cache_folder_;  // program binaries (cl_program_cache.h); empty: none
  std::string cache_salt_;    // platform, device and driver: part of a binary's name
};

ClKernel make_kernel(const ClProgram& program, const char* name);

// Sets kernel arguments in order: ClMem, or any trivially copyable value.
inline void set_arg(cl_kernel k, cl_uint i, const ClMem& m);
template <class T>
void set_arg(cl_kernel k, cl_uint i, const T& v);
template <class... A>
void set_args(const ClKernel& k, const A&... args) {
  cl_uint i = 0;
  (set_arg(k.get(), i++, args), ...);
}

}  // namespace rg

#include "host/opencl/cl_context_inl.h"
