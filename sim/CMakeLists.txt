add_library(mjbench_sim
  camera_frame.h
  example_scene.cc
  gl_context.cc
  gripper.cc
  image_io.cc
  mjcf.cc
  mujoco_guard.cc
  observation.cc
  renderer.cc
  scene.cc
  scene_edits.cc
  simulation.cc
  urdf_import.cc)
target_include_directories(mjbench_sim PUBLIC ${PROJECT_SOURCE_DIR})
mjbench_use_precompiled_headers(mjbench_sim LIBRARY)
target_compile_definitions(mjbench_sim PRIVATE MJBENCH_ASSET_DIR="${MJBENCH_ASSET_DIR}")
if(MJBENCH_GL STREQUAL "egl")
  target_compile_definitions(mjbench_sim PRIVATE MJBENCH_GL_EGL=1)
endif()
target_link_libraries(mjbench_sim
  PUBLIC mjbench_mujoco Eigen3::Eigen
  PRIVATE PkgConfig::URDFDOM assimp::assimp PNG::PNG PkgConfig::GLBACKEND)
