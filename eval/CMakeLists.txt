# Evaluation beside the engine: benchmarks, sweeps, image comparison, report
# writers and the POV-Ray route. It links the engine; nothing in core/ links it.
add_library(specula_eval STATIC
  bench.cpp
  bench_culling.cpp
  bench_scaling.cpp
  format.cpp
  gl_compare.cpp
  image_compare.cpp
  perceptual.cpp
  povray_export.cpp
  povray_run.cpp
  report.cpp
  sweep.cpp
  shard_parts.cpp
  sweep_rows.cpp
  bench_rows.cpp
  bench_floor.cpp
  budget.cpp
  feature_strip.cpp)
target_link_libraries(specula_eval PUBLIC specula_core PRIVATE PkgConfig::OIIO)
