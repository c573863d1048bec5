# builtin_gltf: writes a built-in character as glTF, for the regenerate scripts here (the
# committed Draco and meshopt variants) and in ../morph (the morphing files); not a test itself.
find_package(nlohmann_json REQUIRED)
add_executable(builtin_gltf builtin_gltf.cpp)
target_link_libraries(builtin_gltf PRIVATE skinray_scenes skinray_skinning
  nlohmann_json::nlohmann_json)
