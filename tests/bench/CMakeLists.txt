# Google Benchmark executables: built by default, not run by CTest. Run e.g.
#   build/tests/bench/skinning_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
find_package(benchmark REQUIRED)

function(skinray_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE skinray_renderer skinray_scenes skinray_skinning
    benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE SKINRAY_SHARED_MODELS="${SKINRAY_SHARED_MODELS}")
endfunction()

skinray_add_bench(skinning_bench skinning_bench.cpp)
skinray_add_bench(loader_bench loader_bench.cpp)
skinray_add_bench(render_bench render_bench.cpp)
skinray_add_bench(turntable_bench turntable_bench.cpp)
skinray_add_bench(stats_bench stats_bench.cpp)
skinray_add_bench(limit_bench limit_bench.cpp)

# Not a Google Benchmark: a whole process that only loads the image module (tests/bench/summary).
add_executable(image_module_load image_module_load.cpp)
target_link_libraries(image_module_load PRIVATE skinray_renderer)
