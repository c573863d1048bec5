cmake_minimum_required(VERSION 3.25)
project(skinray VERSION 0.1.0 LANGUAGES CXX
  DESCRIPTION "Ray-traced comparison of skinned-normal methods for glTF characters")

# Release by default: the renders and the benchmarks are meaningless in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SKINRAY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SKINRAY_BUILD_TESTS "Build the unit tests and benchmarks" ON)

add_compile_options(-Wall -Wextra)
if(SKINRAY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(GIF 5.2 REQUIRED)  # giflib: GIF encoding with its median-cut quantizer
# OIIO's CMake config names a missing /usr/include/opencv4 on Debian 12: use pkg-config.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

add_subdirectory(skinning)
add_subdirectory(scenes)
add_subdirectory(renderer)

if(SKINRAY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# A Debian package from the install rules: cpack -G DEB --config BUILD/CPackConfig.cmake. Its
# library dependencies come from dpkg-shlibdeps (package dpkg-dev); the fonts of the stills'
# text and ffmpeg (--mp4) are named here.
set(CPACK_PACKAGE_NAME skinray)
set(CPACK_PACKAGE_VENDOR "skinray")
set(CPACK_PACKAGE_CONTACT "skinray developers <skinray@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "fonts-dejavu-core")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "ffmpeg")
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_GENERATOR DEB)
include(CPack)
