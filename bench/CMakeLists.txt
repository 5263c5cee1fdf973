# Google Benchmark micro-benchmarks of the hot host-side pieces.
find_package(benchmark REQUIRED)
file(GLOB RG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/micro/*_bench.cpp)
if(RG_BENCH_SOURCES)
  add_executable(rastergi_bench ${RG_BENCH_SOURCES})
  target_compile_options(rastergi_bench PRIVATE ${RG_WARNINGS})
  target_link_libraries(rastergi_bench PRIVATE rg_stages benchmark::benchmark_main)
  target_compile_definitions(rastergi_bench PRIVATE RASTERGI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
