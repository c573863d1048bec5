# The skinray command: one file per subcommand, and the option parsing, progress and messages
# they share, as a library (tests/cli/ tests it) and the executable around main.cpp.
add_library(skinray_cli STATIC
  bake_command.cpp
  character_options.cpp
  check_command.cpp
  command_line.cpp
  compare_command.cpp
  compare_figure_options.cpp
  frame_selection.cpp
  info_command.cpp
  junit_report.cpp
  method_help.cpp
  name_suggestions.cpp
  output_names.cpp
  pose_command.cpp
  render_command.cpp
  render_options.cpp
  stats_command.cpp
  turntable_command.cpp
  turntable_progress.cpp
  report_command.cpp
  version.cpp
  signal_cleanup.cpp
)
# skinray --version's header, checked on every build (version.cmake rewrites it only when the
# commit or the versions change).
set(SKINRAY_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/skinray_version.h)
add_custom_target(skinray_version_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${SKINRAY_VERSION_HEADER}
    -DVERSION=${PROJECT_VERSION} -DOIIO_VERSION=${OIIO_VERSION}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${SKINRAY_VERSION_HEADER}
  COMMENT "skinray --version")
add_dependencies(skinray_cli skinray_version_header)
target_include_directories(skinray_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(skinray_cli PUBLIC skinray_renderer skinray_scenes CLI11::CLI11
  nlohmann_json::nlohmann_json)
# CLI11 is header-only, and compiling its inline code took about half of each command file's
# time: the files are compiled in a few batches instead, so that it is compiled a few times.
set_target_properties(skinray_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 5)

add_executable(skinray main.cpp)
target_link_libraries(skinray PRIVATE skinray_cli)

# `cmake --install BUILD --prefix DIR` (and cpack -G DEB): DIR/bin/skinray, its image module in
# DIR/lib/skinray/, where the command looks for it beside its own folder
# (renderer/images/image_library.cpp).
install(TARGETS skinray RUNTIME DESTINATION bin)
