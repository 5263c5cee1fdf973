/* Reports sizeof of every shared struct as the device compiler sees it, so a test can
 * compare with the host's static_asserts (tests/cl_context_test.cpp). */
#include "photon_types.h"
#include "shared_types.h"

__kernel void layout_probe(__global int* out) {
  out[0] = sizeof(RgTriangle);
  out[1] = sizeof(RgMaterial);
  out[2] = sizeof(RgBvhNode);
  out[3] = sizeof(RgLight);
  out[4] = sizeof(RgCamera);
  out[5] = sizeof(RgTraceParams);
  out[6] = sizeof(RgRay);
  out[7] = sizeof(RgHit);
  out[8] = sizeof(RgGatherPoint);
  out[9] = sizeof(RgLightSample);
  out[10] = sizeof(RgPrimaryHit);
  out[11] = sizeof(RgGatherParams);
  out[12] = sizeof(RgPhoton);
  out[13] = sizeof(RgQuery);
  out[14] = sizeof(RgDensityParams);
  out[15] = sizeof(RgSurfaceHit);
  out[16] = sizeof(RgEmitterSample);
}
