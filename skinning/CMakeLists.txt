# Pure math on plain data: GLM only, no I/O.
add_library(skinray_skinning
  angle_error.cpp
  bone_dual_quaternions.cpp
  joint_error_stats.cpp
  joint_regions.cpp
  method_agreement.cpp
  morph_targets.cpp
  name_match.cpp
  animation.cpp
  baked_exact.cpp
  cpu_features.cpp
  error_over_time.cpp
  animation_worst_errors.cpp
  normal_methods.cpp
  posing.cpp
  rest_preparation.cpp
  skinning_job.cpp
  kernel/kernel_dispatch.cpp
  tangent_generation.cpp
  texture_sampling.cpp
  welding.cpp
  worst_time.cpp
)
# What every translation unit of the library and of its kernels is built with.
add_library(skinray_skinning_flags INTERFACE)
target_include_directories(skinray_skinning_flags INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(skinray_skinning_flags INTERFACE glm::glm)
target_compile_definitions(skinray_skinning_flags INTERFACE GLM_FORCE_XYZW_ONLY
  GLM_ENABLE_EXPERIMENTAL)
target_link_libraries(skinray_skinning PUBLIC skinray_skinning_flags)

# The skinning loops: let the compiler fuse multiply-adds (ISO mode turns contraction off) and
# if-convert the selects and inline sqrt (no floating-point traps or errno are used), so that
# the loops vectorize (check with -fopt-info-vec).
set(SKINRAY_LOOP_OPTIONS -ffp-contract=fast -fno-trapping-math -fno-math-errno)
# The sanitizer build exists for the glTF loader's tests. Instrumenting the kernels' many
# template instances (and describing them in debug info) took most of its time, and they are
# tested in the Release build, so they are built uninstrumented there: the kernels, and the
# job's per-vertex passes over the same templates (fallback normals, tangents).
if(SKINRAY_SANITIZE)
  list(APPEND SKINRAY_LOOP_OPTIONS -fno-sanitize=all -g0)
endif()
set_source_files_properties(skinning_job.cpp PROPERTIES COMPILE_OPTIONS "${SKINRAY_LOOP_OPTIONS}")

# The kernels: one translation unit per target, skinning model and (portable loop) side of
# kernel::kSplitK, from one source each (kernel/kernels.h), so that the build compiles them
# side by side. The portable loop's targets by x86-64 level: 3 (AVX2 + FMA) and 1 (baseline).
function(skinray_add_kernel name source)
  add_library(${name} OBJECT ${source})
  target_link_libraries(${name} PRIVATE skinray_skinning_flags)
  target_compile_definitions(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${SKINRAY_LOOP_OPTIONS})
  target_sources(skinray_skinning PRIVATE $<TARGET_OBJECTS:${name}>)
endfunction()
foreach(model kLinearBlend kDualQuaternion)
  foreach(level 3 1)
    foreach(upper 0 1)
      skinray_add_kernel(skinray_kernel_portable_v${level}_${model}_${upper}
        kernel/portable_kernels.cpp SKINRAY_PORTABLE_LEVEL=${level}
        SKINRAY_KERNEL_MODEL=${model} SKINRAY_KERNEL_UPPER_K=${upper})
    endforeach()
  endforeach()
  skinray_add_kernel(skinray_kernel_avx512_${model} kernel/avx512_kernels.cpp
    SKINRAY_KERNEL_MODEL=${model})
endforeach()

# The exact normal for an engine's shader (shaders/README.md): installed beside the command, for
# the files `skinray bake` writes.
install(FILES shaders/exact_normal.glsl shaders/three_exact_normals.js
  DESTINATION share/skinray/shaders)
