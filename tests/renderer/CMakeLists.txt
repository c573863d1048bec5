# Tests of renderer/: the tracer against closed forms, images, layouts, the camera.
skinray_add_test(renderer_tests LABEL renderer
  SOURCES frame_renderer_test.cpp image_output_test.cpp compare_layout_test.cpp
    character_render_test.cpp
  LIBS skinray_renderer skinray_scenes skinray_skinning)

# Turntable frame scheduling and assembly, and the turntable command end to end.
skinray_add_test(turntable_tests LABEL renderer
  SOURCES turntable_test.cpp
  LIBS skinray_renderer)
target_compile_definitions(turntable_tests PRIVATE SKINRAY_CLI="$<TARGET_FILE:skinray>")
add_dependencies(turntable_tests skinray)

# render and compare end to end through the skinray command.
skinray_add_test(render_cli_tests LABEL renderer
  SOURCES render_cli_test.cpp
  LIBS skinray_renderer nlohmann_json::nlohmann_json)
target_compile_definitions(render_cli_tests PRIVATE SKINRAY_CLI="$<TARGET_FILE:skinray>")
add_dependencies(render_cli_tests skinray)
