# benchmark library: protocols, the episode runner, worker-process sweeps, records, episode videos
# (MP4 through OpenCV's VideoWriter, thumbnails as PNG; Debian's split OpenCV -dev packages ship no
# CMake config, so the libraries are found one by one, as in perturbations/) and the export of demos
# to RLBench's on-disk layout (pickles written by pickle.cc).
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_CORE_LIBRARY opencv_core REQUIRED)
find_library(OPENCV_IMGPROC_LIBRARY opencv_imgproc REQUIRED)
find_library(OPENCV_IMGCODECS_LIBRARY opencv_imgcodecs REQUIRED)
find_library(OPENCV_VIDEOIO_LIBRARY opencv_videoio REQUIRED)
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
  MJBENCH_VERSION="${PROJECT_VERSION}")
find_package(Threads REQUIRED)
target_link_libraries(mjbench_benchmark
  PUBLIC mjbench_policy mjbench_perturbations mjbench_tasks mjbench_sim nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads ${OPENCV_VIDEOIO_LIBRARY} ${OPENCV_IMGCODECS_LIBRARY} ${OPENCV_IMGPROC_LIBRARY}
          ${OPENCV_CORE_LIBRARY})
