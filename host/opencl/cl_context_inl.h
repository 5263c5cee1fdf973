// Template parts of cl_context.h.
#pragma once

#include "host/base/error.h"

namespace rg {

inline void set_arg(cl_kernel k, cl_uint i, const ClMem& m) {
  cl_mem h = m.get();
  CL_CHECK(clSetKernelArg(k, i, sizeof(cl_mem), &h));
}

template <class T>
void set_arg(cl_kernel k, cl_uint i, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  CL_CHECK(clSetKernelArg(k, i, sizeof(T), &v));
}

}  // namespace rg
