# Pure math on plain data: GLM only, no I/O.
add_library(skinray_skinning
  angle_error.cpp
  bone_dual_quaternions.cpp
  joint_error_stats.cpp
  joint_regions.cpp
  animation.cpp
  cpu_features.cpp
  error_over_time.cpp
  normal_methods.cpp
  posing.cpp
  rest_preparation.cpp
  skinning_avx512.cpp
  skinning_job.cpp
  skinning_portable.cpp
  tangent_generation.cpp
  texture_sampling.cpp
  welding.cpp
)
target_include_directories(skinray_skinning PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skinray_skinning PUBLIC glm::glm)
target_compile_definitions(skinray_skinning PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
# The skinning loops: let the compiler fuse multiply-adds (ISO mode turns contraction off) and
# if-convert the selects and inline sqrt (no floating-point traps or errno are used), so that
# the loops vectorize (check with -fopt-info-vec).
set_source_files_properties(skinning_job.cpp skinning_portable.cpp skinning_avx512.cpp
  PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=fast;-fno-trapping-math;-fno-math-errno")
# The sanitizer build exists for the glTF loader's tests. Instrumenting the kernels' many
# template instances (and describing them in debug info) took most of its time, and they are
# tested in the Release build, so they are built uninstrumented there: the kernel files, and
# the job's per-vertex passes over the same templates (fallback normals, tangents).
if(SKINRAY_SANITIZE)
  set_property(SOURCE skinning_avx512.cpp skinning_portable.cpp skinning_job.cpp APPEND PROPERTY
    COMPILE_OPTIONS -fno-sanitize=all -g0)
endif()
