add_library(skinray_renderer
  # The entry points the commands call: a still, a report, a check SPEC's cases, their JSON
  check_run.cpp
  check_spec.cpp
  facing.cpp
  method_verdict.cpp
  report.cpp
  report_summary.cpp
  study.cpp
  study_json.cpp
  study_options.cpp
  # images/: the OpenImageIO module's interface, image files, GIF/MP4, comparison, colour maps
  images/colormap.cpp
  images/error_colours.cpp
  images/image_compare.cpp
  images/image_library.cpp
  images/image_output.cpp
  images/palette_dither.cpp
  images/video_output.cpp
  # tracing/: the Embree scene, the tiled tracer, Phong and error shading
  tracing/auto_scale.cpp
  tracing/embree_device.cpp
  tracing/frame_renderer.cpp
  tracing/frame_tracer.cpp
  tracing/kernel_report.cpp
  tracing/material_model.cpp
  tracing/panel_pixels.cpp
  tracing/ray_scene.cpp
  tracing/tone_curve.cpp
  tracing/visible_error.cpp
  tracing/visible_vertices.cpp
  # figures/: panel sizes, layouts, the comparison still, close-ups, charts, the HTML page
  figures/close_up_focus.cpp
  figures/close_up_thumbnail.cpp
  figures/close_up_view.cpp
  figures/compare_layout.cpp
  figures/compare_still.cpp
  figures/error_charts.cpp
  figures/panel_size.cpp
  figures/plot.cpp
  figures/report_page.cpp
  # turntable/: the frame loop, its folder's manifest and assembly
  turntable/turntable.cpp
  turntable/turntable_assembly.cpp
)
# The colour maps' tables, computed by OpenImageIO at build time (colormap.h).
add_executable(colormap_tables_tool images/colormap_tables_tool.cpp)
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
  PkgConfig::CAIRO GIF::GIF nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

# OpenImageIO, in a module of its own that skinray_renderer loads with dlopen when an image is
# first needed (image_library.h): nothing else links it, so commands without images never load
# its ~260 libraries. Built next to the skinray command, where the loader looks first; the path
# given here is where other executables of this build (tests, benchmarks) find it.
add_library(skinray_images MODULE images/image_library_oiio.cpp)
target_include_directories(skinray_images PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(skinray_images PRIVATE PkgConfig::OIIO)
set_target_properties(skinray_images PROPERTIES PREFIX "lib" OUTPUT_NAME skinray_images
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/cli)
add_dependencies(skinray_renderer skinray_images)
install(TARGETS skinray_images LIBRARY DESTINATION lib/skinray)
target_compile_definitions(skinray_renderer PRIVATE
  SKINRAY_IMAGE_MODULE="$<TARGET_FILE:skinray_images>")

add_subdirectory(cli)
