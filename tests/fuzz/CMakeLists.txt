# libFuzzer target for the scene loaders (scene JSON, OBJ, MTL): the scene library as
# the renderer links it, built with libFuzzer's coverage and ASan + UBSan (the top-level
# CMakeLists.txt instruments every library under RASTERGI_FUZZ and compiles
# tinyobjloader's implementation into it). Input format and what counts as a finding:
# scene_fuzz.cpp.
add_executable(scene_fuzz scene_fuzz.cpp)
target_compile_options(scene_fuzz PRIVATE ${RG_WARNINGS})
target_link_options(scene_fuzz PRIVATE -fsanitize=fuzzer)
target_link_libraries(scene_fuzz PRIVATE rg_scene)
