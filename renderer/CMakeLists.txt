add_library(skinray_renderer
  colormap.cpp
  compare_layout.cpp
  compare_still.cpp
  report_page.cpp
  embree_device.cpp
  frame_renderer.cpp
  frame_tracer.cpp
  image_output.cpp
  ray_scene.cpp
  turntable.cpp
  video_output.cpp
)
target_link_libraries(skinray_renderer PUBLIC skinray_skinning skinray_scenes embree TBB::tbb
  PkgConfig::OIIO GIF::GIF)

add_subdirectory(cli)
