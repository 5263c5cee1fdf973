# libFuzzer target for the scene loaders (scene JSON, OBJ, MTL): the loader's sources
# and tinyobjloader's, compiled here with libFuzzer's coverage and ASan + UBSan (the
# Debian tinyobjloader library is not instrumented). Needs clang. Input format and
# what counts as a finding: scene_fuzz.cpp.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RASTERGI_FUZZ=ON needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++")
endif()
set(RG_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
add_executable(scene_fuzz scene_fuzz.cpp tinyobj_impl.cpp
  ${CMAKE_SOURCE_DIR}/host/scene_loader.cpp ${CMAKE_SOURCE_DIR}/host/obj_check.cpp
  ${CMAKE_SOURCE_DIR}/host/scene.cpp ${CMAKE_SOURCE_DIR}/host/error.cpp
  ${CMAKE_SOURCE_DIR}/host/embedded_files.cpp)
target_include_directories(scene_fuzz PRIVATE ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}
                           ${CMAKE_SOURCE_DIR}/tests)
target_compile_options(scene_fuzz PRIVATE ${RG_WARNINGS} ${RG_FUZZ_FLAGS})
target_link_options(scene_fuzz PRIVATE ${RG_FUZZ_FLAGS})
target_link_libraries(scene_fuzz PRIVATE glm::glm nlohmann_json::nlohmann_json)
# Third-party code: instrumented, but its warnings are not ours.
set_source_files_properties(tinyobj_impl.cpp PROPERTIES COMPILE_OPTIONS -w)
