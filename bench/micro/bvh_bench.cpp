// Micro-benchmarks of the host-side BVH build, so a regression shows up without a full
// render: the Cornell caustics scene (41k triangles) and a 1M-triangle soup.
#include <benchmark/benchmark.h>

#include <random>

#include "host/scene/bvh.h"
#include "host/scene/scene.h"

namespace {

std::vector<RgTriangle> soup(int n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f), o(-0.01f, 0.01f);
  std::vector<RgTriangle> tris(n);
  for (RgTriangle& t : tris) {
    float c[3] = {u(rng), u(rng), u(rng)};
    for (float* v : {t.v0, t.v1, t.v2})
      for (int k = 0; k < 3; ++k) v[k] = c[k] + o(rng);
  }
  return tris;
}

void BM_BvhBuildSoup(benchmark::State& state) {
  auto tris = soup(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(rg::build_bvh(tris));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_BvhBuildSoup)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

void BM_BvhBuildCornellCaustics(benchmark::State& state) {
  rg::Scene s = rg::load_scene(RASTERGI_SOURCE_DIR "/scenes/cornell-caustics");
  for (auto _ : state) benchmark::DoNotOptimize(rg::build_bvh(s.triangles));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.triangles.size()));
}
BENCHMARK(BM_BvhBuildCornellCaustics)->Unit(benchmark::kMillisecond);

}  // namespace
