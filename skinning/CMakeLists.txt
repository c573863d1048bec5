# Pure math on plain data: GLM only, no I/O.
add_library(skinray_skinning
  angle_error.cpp
  animation.cpp
  normal_methods.cpp
  posing.cpp
  rest_preparation.cpp
  skinning_job.cpp
)
target_include_directories(skinray_skinning PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skinray_skinning PUBLIC glm::glm)
target_compile_definitions(skinray_skinning PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
