add_library(skinray_renderer
  embree_device.cpp
)
target_link_libraries(skinray_renderer PUBLIC skinray_skinning skinray_scenes embree TBB::tbb
  PkgConfig::OIIO)

add_subdirectory(cli)
