find_package(GTest REQUIRED)
include(GoogleTest)

# Real characters, when the workplace's shared folder is beside the repository.
set(SKINRAY_SHARED_MODELS "${PROJECT_SOURCE_DIR}/../shared/models" CACHE PATH
    "Folder of shared glTF test characters (tests using it skip when it is absent)")

# skinray_add_test(NAME LABEL label SOURCES a.cpp b.cpp LIBS lib...)
function(skinray_add_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SKINRAY_SHARED_MODELS="${SKINRAY_SHARED_MODELS}"
    SKINRAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SKINRAY_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(skinning)
add_subdirectory(scenes)
add_subdirectory(renderer)
add_subdirectory(golden)
add_subdirectory(cli)
add_subdirectory(browser)
add_subdirectory(bench)
add_subdirectory(data/compressed)
