# myoface_render: software rasteriser (z-buffer, Gouraud/Lambert, wireframe, overlays,
# PNG via stb_image_write), rig rendering and contact sheets, glTF 2.0 export (tinygltf).
add_library(myoface_render STATIC
  src/gltf_export.cpp
  src/png_writer.cpp
  src/rasterizer.cpp
  src/rig_observability.cpp
  src/rig_render.cpp
  src/text.cpp
)
target_include_directories(myoface_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(TinyGLTF REQUIRED)
# whole_file: the -o outputs (PNG, glTF) are written whole or not at all.
target_link_libraries(myoface_render PUBLIC myoface_runtime PRIVATE myoface_rig_host TinyGLTF::TinyGLTF Eigen3::Eigen myoface_warnings)

# bench_render: the rasteriser on the default rig (Google Benchmark, like tests/*/bench_*).
if(MYOFACE_BUILD_BENCHMARKS AND TARGET myoface_default_rig)
  find_package(benchmark REQUIRED)
  add_executable(bench_render bench/bench_render.cpp)
  target_link_libraries(bench_render PRIVATE myoface_render myoface_default_rig benchmark::benchmark myoface_warnings)
endif()
