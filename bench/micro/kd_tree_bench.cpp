// Micro-benchmarks of the photon map's kd-tree build (host) and k-NN density estimate
// (OpenCL kernel, timed on the device's own clock) over uniform photons on a plane.
#include <benchmark/benchmark.h>

#include <random>

#include "host/opencl/cl_context.h"
#include "host/scene/kd_tree.h"
#include "host/stages/photons/photon_density.h"

namespace {

std::vector<RgPhoton> plane_photons(std::size_t n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<RgPhoton> p(n);
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = {};
    p[i].pos[0] = u(rng);
    p[i].pos[1] = u(rng);
    p[i].normal[2] = 1.0f;
    p[i].power[0] = 1.0f;
    p[i].key = static_cast<rg_u32>(i);
  }
  return p;
}

void BM_KdTreeBuild(benchmark::State& state) {
  const auto base = plane_photons(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    state.PauseTiming();
    auto p = base;
    state.ResumeTiming();
    rg::build_kd_tree(p);
    benchmark::DoNotOptimize(p.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_KdTreeBuild)->Arg(100000)->Arg(1000000)->Arg(4000000)->Unit(benchmark::kMillisecond);

void BM_KnnDensity(benchmark::State& state) {
  auto p = plane_photons(static_cast<std::size_t>(state.range(0)));
  rg::build_kd_tree(p);
  rg::ClContext cl;
  rg::PhotonDensity d(cl, p);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<RgQuery> q(100000);
  for (RgQuery& x : q) {
    x = {};
    x.pos[0] = u(rng);
    x.pos[1] = u(rng);
    x.normal[2] = 1.0f;
  }
  rg::DensitySettings s;
  s.k = static_cast<unsigned>(state.range(1));
  s.max_radius = 0.1f;
  for (auto _ : state) {
    rg::DensityResult r = d.estimate(q, s);
    state.SetIterationTime(r.kernel_seconds);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(q.size()));
}
BENCHMARK(BM_KnnDensity)
    ->Args({1000000, 64})
    ->Args({1000000, 100})
    ->Args({4000000, 100})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
