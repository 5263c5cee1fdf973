cmake_minimum_required(VERSION 3.25)
project(rastergi VERSION 0.1.0 LANGUAGES CXX)

# Release by default: references and benchmarks are meaningless in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RASTERGI_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(RASTERGI_TESTS "Build the tests" ON)
option(RASTERGI_BENCH "Build the micro-benchmarks" ON)
option(RASTERGI_SANITIZE "Build every target with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(RASTERGI_FUZZ "Build the libFuzzer target for the scene loaders (clang only)" OFF)

# Before any target, so that every target (libraries, CLI, tests, bench) is instrumented.
if(RASTERGI_SANITIZE)
  set(RG_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
      -fno-sanitize-recover=undefined)
  add_compile_options(${RG_SANITIZE_FLAGS})
  add_link_options(${RG_SANITIZE_FLAGS})
endif()

# The fuzz build instruments every library for libFuzzer's coverage and ASan + UBSan;
# only the fuzz target links libFuzzer itself (tests/fuzz/CMakeLists.txt).
if(RASTERGI_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RASTERGI_FUZZ=ON needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(RG_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer)
  add_compile_options(-fsanitize=fuzzer-no-link ${RG_FUZZ_FLAGS})
  add_link_options(${RG_FUZZ_FLAGS})
endif()

find_package(OpenCL REQUIRED)
find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's OpenImageIO config lists /usr/include/opencv4 although nothing we use needs
# OpenCV; drop include paths that do not exist rather than install OpenCV's headers.
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_kept "")
foreach(_d IN LISTS _oiio_inc)
  if(EXISTS "${_d}")
    list(APPEND _oiio_kept "${_d}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_kept}")
find_package(tinyobjloader REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(pugixml REQUIRED)
# tinygltf is used from Debian's header (libtinygltf-dev): host/scene/tinygltf_impl.cpp
# compiles its implementation with our options, so its library is not linked.
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

set(RG_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# GCC 12 reports a false -Wrestrict inside libstdc++ for "literal" + std::string&&
# (GCC bug 105329); it would fail -Werror on ordinary string building.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND RG_WARNINGS -Wno-restrict)
endif()
if(RASTERGI_WERROR)
  list(APPEND RG_WARNINGS -Werror)
endif()

# --- Shaders: GLSL -> SPIR-V in the build folder (never the source tree). --------
# Built for Vulkan 1.2: lavapipe validates these clean without maintenance4.
file(GLOB RG_SHADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/vk/shaders/*.comp
     ${CMAKE_SOURCE_DIR}/vk/shaders/*.vert ${CMAKE_SOURCE_DIR}/vk/shaders/*.frag)
file(GLOB RG_SHADER_INCLUDES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/vk/shaders/*.glsl)
set(RG_SPIRV_DIR ${CMAKE_BINARY_DIR}/spirv)
set(RG_SPIRV "")
foreach(src IN LISTS RG_SHADERS)
  get_filename_component(name ${src} NAME)
  set(spv ${RG_SPIRV_DIR}/${name}.spv)
  add_custom_command(OUTPUT ${spv}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${RG_SPIRV_DIR}
    COMMAND ${GLSLANG_VALIDATOR} --quiet -V --target-env vulkan1.2 -o ${spv} ${src}
    DEPENDS ${src} ${RG_SHADER_INCLUDES} COMMENT "glslang ${name}" VERBATIM)
  list(APPEND RG_SPIRV ${spv})
endforeach()

# --- Embedded files: kernels, SPIR-V, the default scene, the Cycles script. ------------
file(GLOB RG_CL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cl/*.cl ${CMAKE_SOURCE_DIR}/cl/*.h)
set(RG_DEFAULT_SCENE ${CMAKE_SOURCE_DIR}/scenes/cornell-box/scene.json
    ${CMAKE_SOURCE_DIR}/scenes/cornell-box/cornell-box.obj
    ${CMAKE_SOURCE_DIR}/scenes/cornell-box/cornell-box.mtl)
set(RG_EMBED_CPP ${CMAKE_BINARY_DIR}/embedded_files.cpp)
# The Cycles peer's Blender script, written out next to each job it runs.
set(RG_EMBED_LIST ${RG_CL_FILES} ${RG_DEFAULT_SCENE} ${RG_SPIRV}
    ${CMAKE_SOURCE_DIR}/bench/harness/cycles_render.py)
add_custom_command(OUTPUT ${RG_EMBED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${RG_EMBED_CPP} -DROOT=${CMAKE_SOURCE_DIR}
          -DSPIRV_DIR=${RG_SPIRV_DIR} "-DFILES=${RG_EMBED_LIST}"
          -P ${CMAKE_SOURCE_DIR}/host/base/embed.cmake
  DEPENDS ${RG_EMBED_LIST} ${CMAKE_SOURCE_DIR}/host/base/embed.cmake
  COMMENT "Embedding kernels, shaders and the default scene" VERBATIM)

# --- Layers: one static library per folder, each linking only the layers it may use. --
# Includes are rooted at the repository ("host/scene/scene.h"), so a folder's headers
# are named the same from everywhere. rg_layer() also records each layer's folder and
# its dependencies; the test `Layers.IncludeOnlyWhatTheyLink` (tests/check_layers.cmake)
# fails when a file includes a header of a layer its library does not link.
add_library(rg_root INTERFACE)
target_include_directories(rg_root INTERFACE ${CMAKE_SOURCE_DIR})
target_compile_definitions(rg_root INTERFACE CL_TARGET_OPENCL_VERSION=120
                           $<$<CONFIG:Debug>:RASTERGI_DEBUG=1>)
set_property(GLOBAL PROPERTY RG_LAYERS "")
function(rg_layer name dir)
  cmake_parse_arguments(L "" "" "DEPS;LIBS;SOURCES" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
  list(FILTER srcs EXCLUDE REGEX "/main\\.cpp$")  # an executable's entry point
  list(FILTER srcs EXCLUDE REGEX "_module\\.cpp$")  # a loadable module's, built on its own
  add_library(${name} STATIC ${srcs} ${L_SOURCES})
  target_compile_options(${name} PRIVATE ${RG_WARNINGS})
  target_link_libraries(${name} PUBLIC rg_root ${L_DEPS} ${L_LIBS})
  set_property(GLOBAL APPEND PROPERTY RG_LAYERS ${name})
  set_property(GLOBAL PROPERTY RG_LAYER_DIR_${name} ${dir})
  set_property(GLOBAL PROPERTY RG_LAYER_DEPS_${name} ${L_DEPS})
endfunction()

# OpenImageIO lives in a module of its own, loaded on the first image read or write
# (host/base/image_io_abi.h says why), next to the rastergi executable.
add_library(rastergi_image_io MODULE host/base/image_io_module.cpp)
target_compile_options(rastergi_image_io PRIVATE ${RG_WARNINGS})
target_link_libraries(rastergi_image_io PRIVATE rg_root OpenImageIO::OpenImageIO)
set_target_properties(rastergi_image_io PROPERTIES CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
rg_layer(rg_base host/base SOURCES ${RG_EMBED_CPP}
  LIBS nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(rg_base PRIVATE
  RASTERGI_IMAGE_IO_MODULE="$<TARGET_FILE:rastergi_image_io>")
add_dependencies(rg_base rastergi_image_io)
# The fuzz build compiles tinyobjloader's implementation into the scene library, so that
# libFuzzer sees its branches and the sanitizers check it (Debian's is not instrumented).
if(RASTERGI_FUZZ)
  rg_layer(rg_scene host/scene DEPS rg_base SOURCES ${CMAKE_SOURCE_DIR}/tests/fuzz/tinyobj_impl.cpp
    LIBS glm::glm nlohmann_json::nlohmann_json pugixml::pugixml)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/tests/fuzz/tinyobj_impl.cpp PROPERTIES
    COMPILE_OPTIONS -w)  # third-party code: instrumented, but its warnings are not ours
else()
  rg_layer(rg_scene host/scene DEPS rg_base
    LIBS glm::glm tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json pugixml::pugixml)
endif()
target_include_directories(rg_scene SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIR})
set_source_files_properties(${CMAKE_SOURCE_DIR}/host/scene/tinygltf_impl.cpp PROPERTIES
  COMPILE_OPTIONS -w)  # third-party code: its warnings are not ours
rg_layer(rg_opencl host/opencl DEPS rg_base rg_scene LIBS OpenCL::OpenCL)
rg_layer(rg_vulkan vk DEPS rg_base LIBS Vulkan::Vulkan)
rg_layer(rg_stages host/stages DEPS rg_base rg_scene rg_opencl rg_vulkan)
rg_layer(rg_reference host/reference DEPS rg_base rg_scene rg_opencl)
target_compile_definitions(rg_reference PRIVATE RASTERGI_VERSION="${PROJECT_VERSION}")
rg_layer(rg_render host/render DEPS rg_stages)
rg_layer(rg_bench bench/harness DEPS rg_render rg_reference)

# The CLI: every subcommand and the flag table in a library (the tests parse flags with
# it), main() alone in the executable.
rg_layer(rg_cli host/cli DEPS rg_bench rg_render rg_reference LIBS CLI11::CLI11)
add_executable(rastergi host/cli/main.cpp)
target_compile_options(rastergi PRIVATE ${RG_WARNINGS})
target_link_libraries(rastergi PRIVATE rg_cli)
if(RASTERGI_SANITIZE)
  target_sources(rastergi PRIVATE tests/sanitizer_options.cpp)
endif()

# The layer table for the include check: per layer its folder and the folders of every
# layer it reaches through its dependencies.
function(rg_layer_closure name out)
  set(seen "")
  set(todo ${name})
  while(todo)
    list(POP_FRONT todo cur)
    if(cur IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${cur})
    get_property(deps GLOBAL PROPERTY RG_LAYER_DEPS_${cur})
    list(APPEND todo ${deps})
  endwhile()
  set(dirs "")
  foreach(l IN LISTS seen)
    get_property(d GLOBAL PROPERTY RG_LAYER_DIR_${l})
    list(APPEND dirs ${d})
  endforeach()
  set(${out} ${dirs} PARENT_SCOPE)
endfunction()
get_property(_layers GLOBAL PROPERTY RG_LAYERS)
set(_table "# Generated by CMakeLists.txt: layer;folder;folders it may include\n")
foreach(l IN LISTS _layers)
  get_property(d GLOBAL PROPERTY RG_LAYER_DIR_${l})
  rg_layer_closure(${l} reach)
  list(JOIN reach "," reach_s)
  string(APPEND _table "${l}|${d}|${reach_s}\n")
endforeach()
file(WRITE ${CMAKE_BINARY_DIR}/layers.txt "${_table}")

if(RASTERGI_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RASTERGI_BENCH)
  add_subdirectory(bench)
endif()
if(RASTERGI_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
