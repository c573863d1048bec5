add_library(skinray_renderer
  atomic_file.cpp
  embree_device.cpp
  mesh_export.cpp
)
target_link_libraries(skinray_renderer PUBLIC skinray_skinning skinray_scenes embree TBB::tbb
  PkgConfig::OIIO)

add_subdirectory(cli)
