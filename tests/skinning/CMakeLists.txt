# Tests of skinning/ (and of the built-in characters it is tested on), one executable.
skinray_add_test(skinning_tests LABEL skinning
  SOURCES
    angle_error_test.cpp
    base_text_test.cpp
    joint_regions_test.cpp
    joint_error_stats_test.cpp
    error_over_time_test.cpp
    posing_test.cpp
    rest_preparation_test.cpp
    welding_test.cpp
    input_cost_test.cpp
    flat_shading_test.cpp
    skinning_job_test.cpp
    morph_targets_test.cpp
    skinning_kernels_test.cpp
    animation_test.cpp
    builtin_characters_test.cpp
    convergence_test.cpp
    dual_quaternion_test.cpp
    dual_quaternion_characters_test.cpp
    tangent_generation_test.cpp
    tangent_frames_test.cpp
    normal_map_convergence_test.cpp
    normal_map_test.cpp
    worst_time_test.cpp
  LIBS skinray_skinning skinray_scenes nlohmann_json::nlohmann_json)
target_include_directories(skinning_tests PRIVATE ${PROJECT_SOURCE_DIR})
