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
  image_library.cpp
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
# The colour maps' tables, computed by OpenImageIO at build time (colormap.h).
add_executable(colormap_tables_tool colormap_tables_tool.cpp)
target_include_directories(colormap_tables_tool PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(colormap_tables_tool PRIVATE PkgConfig::OIIO glm::glm)
set(SKINRAY_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(OUTPUT ${SKINRAY_GENERATED}/colormap_tables.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SKINRAY_GENERATED}
  COMMAND colormap_tables_tool ${SKINRAY_GENERATED}/colormap_tables.h
  DEPENDS colormap_tables_tool
  COMMENT "OpenImageIO's colour map tables")
target_sources(skinray_renderer PRIVATE ${SKINRAY_GENERATED}/colormap_tables.h)
target_include_directories(skinray_renderer PRIVATE ${SKINRAY_GENERATED})

target_link_libraries(skinray_renderer PUBLIC skinray_skinning skinray_scenes embree TBB::tbb
  PkgConfig::CAIRO GIF::GIF ${CMAKE_DL_LIBS})

# OpenImageIO, in a module of its own that skinray_renderer loads with dlopen when an image is
# first needed (image_library.h): nothing else links it, so commands without images never load
# its ~260 libraries. Built next to the skinray command, where the loader looks first; the path
# given here is where other executables of this build (tests, benchmarks) find it.
add_library(skinray_images MODULE image_library_oiio.cpp)
target_include_directories(skinray_images PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(skinray_images PRIVATE PkgConfig::OIIO)
set_target_properties(skinray_images PROPERTIES PREFIX "lib" OUTPUT_NAME skinray_images
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/cli)
add_dependencies(skinray_renderer skinray_images)
target_compile_definitions(skinray_renderer PRIVATE
  SKINRAY_IMAGE_MODULE="$<TARGET_FILE:skinray_images>")

add_subdirectory(cli)
