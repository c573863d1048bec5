add_executable(skinray
  main.cpp
  character_options.cpp
  compare_command.cpp
  info_command.cpp
  pose_command.cpp
  render_command.cpp
  render_options.cpp
  stats_command.cpp
  stats_json.cpp
  turntable_command.cpp
)
target_link_libraries(skinray PRIVATE skinray_renderer skinray_scenes CLI11::CLI11
  nlohmann_json::nlohmann_json)
