add_library(skinray_renderer
  auto_scale.cpp
  close_up_focus.cpp
  close_up_view.cpp
  colormap.cpp
  compare_layout.cpp
  compare_still.cpp
  embree_device.cpp
  error_charts.cpp
  frame_renderer.cpp
  frame_tracer.cpp
  image_compare.cpp
  kernel_report.cpp
  image_output.cpp
  panel_pixels.cpp
  panel_size.cpp
  plot.cpp
  ray_scene.cpp
  report_page.cpp
  turntable.cpp
  video_output.cpp
  visible_vertices.cpp
)
target_link_libraries(skinray_renderer PUBLIC skinray_skinning skinray_scenes embree TBB::tbb
  PkgConfig::OIIO PkgConfig::CAIRO GIF::GIF)

add_subdirectory(cli)
