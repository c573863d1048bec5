# The skinray command: one file per subcommand, and the option parsing, progress and messages
# they share, as a library (tests/cli/ tests it) and the executable around main.cpp.
add_library(skinray_cli STATIC
  character_options.cpp
  check_command.cpp
  compare_command.cpp
  frame_selection.cpp
  info_command.cpp
  junit_report.cpp
  method_help.cpp
  pose_command.cpp
  render_command.cpp
  render_options.cpp
  stats_command.cpp
  turntable_command.cpp
  turntable_progress.cpp
  report_command.cpp
)
target_link_libraries(skinray_cli PUBLIC skinray_renderer skinray_scenes CLI11::CLI11
  nlohmann_json::nlohmann_json)

add_executable(skinray main.cpp)
target_link_libraries(skinray PRIVATE skinray_cli)
