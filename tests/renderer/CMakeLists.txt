# Tests of renderer/: the tracer against closed forms, images, layouts, the camera.
skinray_add_test(renderer_tests LABEL renderer
  SOURCES frame_renderer_test.cpp image_output_test.cpp compare_layout_test.cpp
    character_render_test.cpp plot_test.cpp close_up_test.cpp auto_panels_test.cpp
    report_page_test.cpp method_verdict_test.cpp colormap_test.cpp far_from_origin_test.cpp
    worst_view_test.cpp tone_curve_test.cpp
  LIBS skinray_renderer skinray_scenes skinray_skinning PkgConfig::CAIRO PkgConfig::OIIO)

# Turntable frame scheduling, motion, views and assembly (the command: tests/cli/).
skinray_add_test(turntable_tests LABEL renderer
  SOURCES turntable_test.cpp
  LIBS skinray_renderer PkgConfig::OIIO)
