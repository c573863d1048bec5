add_library(skinray_scenes
  atomic_file.cpp
  builtin_characters.cpp
  builtin_gltf.cpp
  character_request.cpp
  camera.cpp
  gltf_accessor.cpp
  gltf_animation.cpp
  gltf_bake.cpp
  gltf_document.cpp
  gltf_draco.cpp
  gltf_files.cpp
  gltf_loader.cpp
  gltf_materials.cpp
  gltf_meshopt.cpp
  gltf_primitive.cpp
  gltf_writer.cpp
  lights.cpp
  limit_surface.cpp
  mesh_export.cpp
  reference.cpp
)
# Debian's tinygltf is a shared library whose header includes stb from here; the loader
# decodes images with the same libstb that libtinygltf links.
find_library(STB_LIBRARY NAMES stb REQUIRED)
# Debian's OpenSubdiv CMake config names static libraries that the package does not ship, so
# the shared CPU library is found directly (the limit surface needs Far only).
# EXT_meshopt_compression (gltf_meshopt.cpp): Debian's libmeshoptimizer-dev 0.18.
find_package(meshoptimizer CONFIG REQUIRED)
find_library(OSD_CPU_LIBRARY NAMES osdCPU REQUIRED)
find_path(OSD_INCLUDE_DIR opensubdiv/far/primvarRefiner.h REQUIRED)
# Debian's libdraco-dev: its CMake config's shared target (KHR_draco_mesh_compression).
# libdraco.so exports a tinygltf of its own (another version, another Model layout): it must
# come after libtinygltf on the link line, so that tinygltf's symbols resolve to Debian's.
find_package(draco CONFIG REQUIRED)
target_link_libraries(skinray_scenes PUBLIC skinray_skinning
  PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer ${STB_LIBRARY}
  ${OSD_CPU_LIBRARY} draco::draco)
target_include_directories(skinray_scenes PRIVATE /usr/include/stb)
