# The skinray command end to end, as a user runs it (tests/cli/cli_runner.h runs it).
add_library(skinray_cli_runner STATIC cli_runner.cpp)
target_include_directories(skinray_cli_runner PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(skinray_cli_runner PRIVATE SKINRAY_CLI="$<TARGET_FILE:skinray>"
  SKINRAY_BINARY_DIR="${PROJECT_BINARY_DIR}")

skinray_add_test(cli_tests LABEL cli
  SOURCES full_disk_test.cpp output_safety_test.cpp small_disk.cpp turntable_cli_test.cpp
    render_cli_test.cpp turntable_options_test.cpp info_pose_cli_test.cpp stats_cli_test.cpp
    stats_joints_cli_test.cpp check_cli_test.cpp report_cli_test.cpp
    image_module_cli_test.cpp skinning_cli_test.cpp reference_cli_test.cpp tangents_cli_test.cpp
    normal_maps_cli_test.cpp reliability_cli_test.cpp hostile_cli_test.cpp
    worst_view_cli_test.cpp messages_cli_test.cpp pose_colours_cli_test.cpp
    clip_time_cli_test.cpp morph_cli_test.cpp bake_cli_test.cpp
  LIBS skinray_cli_runner skinray_cli skinray_renderer skinray_scenes skinray_skinning
    PkgConfig::OIIO nlohmann_json::nlohmann_json)
add_dependencies(cli_tests skinray)

# A one-node Slurm cluster on localhost runs renderer/cli/turntable.sbatch (needs root and the
# Debian packages slurm-wlm and munge; skipped, saying so, where the daemons cannot start).
add_test(NAME slurm_turntable
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_turntable_test.sh $<TARGET_FILE:skinray>
    ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_turntable)
set_tests_properties(slurm_turntable PROPERTIES LABELS farm SKIP_RETURN_CODE 77 TIMEOUT 300
  RUN_SERIAL TRUE)

# cmake --install and cpack -G DEB: the installed skinray runs from anywhere with its module
# (needs dpkg-dev for the .deb's dependencies; .ci/run installs it).
add_test(NAME install_and_deb
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/install_test)
set_tests_properties(install_and_deb PROPERTIES LABELS cli TIMEOUT 600)

# EXT_meshopt_compression end to end (the corrupt files come from meshoptimizer's encoder).
find_package(meshoptimizer CONFIG REQUIRED)
skinray_add_test(meshopt_cli_tests LABEL cli
  SOURCES meshopt_cli_test.cpp
  LIBS skinray_cli_runner skinray_scenes skinray_skinning nlohmann_json::nlohmann_json
    meshoptimizer::meshoptimizer)
add_dependencies(meshopt_cli_tests skinray)
