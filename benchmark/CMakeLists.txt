# benchmark library: protocols, the episode runner, worker-process sweeps, records, episode videos
# (MP4 through OpenCV's VideoWriter in a module loaded on demand, thumbnails as PNG through
# libpng; Debian's split OpenCV -dev packages ship no CMake config, so the libraries are found one
# by one, as in perturbations/) and the export of demos to RLBench's on-disk layout (pickles
# written by pickle.cc).
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_CORE_LIBRARY opencv_core REQUIRED)
find_library(OPENCV_IMGPROC_LIBRARY opencv_imgproc REQUIRED)
find_library(OPENCV_IMGCODECS_LIBRARY opencv_imgcodecs REQUIRED)
find_library(OPENCV_VIDEOIO_LIBRARY opencv_videoio REQUIRED)
# The encoder (videoio, over 200 shared libraries with FFmpeg and GStreamer) is a module that
# video.cc loads with dlopen only when a video is written (video_encoder.h): linked into the
# library, it cost every mjbench process and test binary about half a second at start-up.
add_library(mjbench_video_encoder MODULE video_encoder.cc)
target_include_directories(mjbench_video_encoder PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(mjbench_video_encoder SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(mjbench_video_encoder PRIVATE ${OPENCV_VIDEOIO_LIBRARY} ${OPENCV_CORE_LIBRARY})
set_target_properties(mjbench_video_encoder PROPERTIES CXX_VISIBILITY_PRESET hidden)
add_library(mjbench_benchmark
  checkpoint_hash.cc
  episode_runner.cc
  pickle.cc
  protocol.cc
  record.cc
  rlbench_export.cc
  sweep.cc
  video.cc)
target_include_directories(mjbench_benchmark PUBLIC ${PROJECT_SOURCE_DIR})
mjbench_use_precompiled_headers(mjbench_benchmark LIBRARY)
target_include_directories(mjbench_benchmark SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_compile_definitions(mjbench_benchmark PRIVATE
  MJBENCH_PROTOCOL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/protocols"
  MJBENCH_VIDEO_ENCODER_MODULE="$<TARGET_FILE:mjbench_video_encoder>"
  MJBENCH_VERSION="${PROJECT_VERSION}")
find_package(Threads REQUIRED)
target_link_libraries(mjbench_benchmark
  PUBLIC mjbench_policy mjbench_perturbations mjbench_tasks mjbench_sim nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads ${CMAKE_DL_LIBS} ${OPENCV_IMGPROC_LIBRARY} ${OPENCV_CORE_LIBRARY})
add_dependencies(mjbench_benchmark mjbench_video_encoder)
