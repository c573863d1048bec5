add_library(skinray_scenes
  atomic_file.cpp
  builtin_characters.cpp
  camera.cpp
  gltf_loader.cpp
  lights.cpp
  mesh_export.cpp
)
target_link_libraries(skinray_scenes PUBLIC skinray_skinning PRIVATE TinyGLTF::TinyGLTF)
# Debian's tinygltf is a shared library whose header includes stb from here.
target_include_directories(skinray_scenes PRIVATE /usr/include/stb)
