# The engine: one static library per layer, each linked only to the layers
# below it (docs/design.md). cmake/check_layers.cmake fails the build on an
# include that climbs a layer; the link lines below make a call that climbs
# one fail too. No UI, GL or evaluation code in here.

add_library(specula_base STATIC
  base/image.cpp
  base/options.cpp
  base/ray_offset.cpp
  base/thread_pool.cpp
  base/process_memory.cpp)
target_include_directories(specula_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(specula_base PUBLIC Threads::Threads PRIVATE PkgConfig::OIIO)

add_library(specula_texture STATIC
  texture/mip.cpp
  texture/texture.cpp
  texture/texture_convert.cpp)
target_link_libraries(specula_texture PUBLIC specula_base PkgConfig::OSG)

add_library(specula_scene STATIC
  scene/animate.cpp
  scene/extract.cpp
  scene/extract_units.cpp
  scene/extract_raster.cpp
  scene/not_traced.cpp
  scene/extract_text.cpp
  scene/graph_checks.cpp
  scene/graph_edits.cpp
  scene/home_camera.cpp
  scene/load_policy.cpp
  scene/loader.cpp
  scene/loader_isolated.cpp
  scene/loader_messages.cpp
  scene/loader_read.cpp
  scene/loader_server.cpp
  scene/loader_transfer.cpp
  scene/loader_worker.cpp
  scene/photorealism.cpp
  scene/sandbox.cpp
  scene/graph_counts.cpp
  scene/graph_copy.cpp
  scene/instancing.cpp
  scene/instance_moves.cpp
  scene/node_paths.cpp)
# osgText: labels traced as GL draws them (scene/extract_text.cpp).
pkg_check_modules(OSGTEXT REQUIRED IMPORTED_TARGET openscenegraph-osgText)
target_link_libraries(specula_scene PUBLIC specula_texture PRIVATE PkgConfig::OIIO PkgConfig::SECCOMP PkgConfig::OSGTEXT)

add_library(specula_accel STATIC
  accel/accelerator.cpp
  accel/embree_accel.cpp
  accel/osg_accel.cpp)
target_link_libraries(specula_accel PUBLIC specula_scene PRIVATE embree TBB::tbb)

add_library(specula_render STATIC
  render/camera.cpp
  render/preset.cpp
  render/renderer.cpp
  render/settings.cpp
  render/texture_sampling.cpp
  render/tex_units.cpp
  render/tracer.cpp
  render/instance_hit.cpp
  render/adaptive_aa.cpp
  render/fragment_state.cpp
  render/specular_models.cpp
  render/gl_lighting_difference.cpp
  render/mip_difference.cpp
  render/texgen_difference.cpp
  render/view_points.cpp
  render/memory.cpp)
target_link_libraries(specula_render PUBLIC specula_accel nlohmann_json::nlohmann_json)
set_source_files_properties(render/preset.cpp PROPERTIES
  COMPILE_DEFINITIONS SPECULA_BUNDLED_PRESETS="${PROJECT_SOURCE_DIR}/presets")

add_library(specula_inspect STATIC
  inspect/aov.cpp
  inspect/inspect.cpp
  inspect/aov_memory.cpp)
target_link_libraries(specula_inspect PUBLIC specula_render)

# The whole engine, for the front ends and the tests.
add_library(specula_core INTERFACE)
target_link_libraries(specula_core INTERFACE specula_inspect)
