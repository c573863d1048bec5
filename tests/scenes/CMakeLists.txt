# Tests of scenes/ (label `scenes`), also built and run under ASan/UBSan by .ci/run. The
# commands that load files (info, pose) are tested end to end in tests/cli/.
find_package(nlohmann_json REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)  # the encoder makes the meshopt test files

skinray_add_test(scenes_tests LABEL scenes
  SOURCES
    gltf_loader_test.cpp
    gltf_animation_test.cpp
    bad_input_test.cpp
    shared_models_test.cpp
    mesh_export_test.cpp
    gltf_budget_test.cpp
    gltf_uri_test.cpp
    gltf_valid_files_test.cpp
    limit_surface_test.cpp
    gltf_tangents_test.cpp
    clip_time_test.cpp
    gltf_draco_test.cpp
    gltf_meshopt_test.cpp
    gltf_morph_test.cpp
    threejs_morph_test.cpp
    gltf_bake_test.cpp
  LIBS skinray_scenes skinray_skinning nlohmann_json::nlohmann_json ${OSD_CPU_LIBRARY}
    meshoptimizer::meshoptimizer)

