# Tests of scenes/ (label `scenes`). scenes_tests is also built and run under ASan/UBSan by
# .ci/run; scenes_cli_tests drives the skinray binary and skips when it was not built.
find_package(nlohmann_json REQUIRED)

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
  LIBS skinray_scenes skinray_skinning nlohmann_json::nlohmann_json)

skinray_add_test(scenes_cli_tests LABEL scenes
  SOURCES cli_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_include_directories(scenes_cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(scenes_cli_tests skinray)
