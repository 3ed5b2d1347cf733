# perturbations library: COLOSSEUM's factor names and parsing, the interface through which a
# factor edits an episode's scene (factor.h), the factors, and their procedural texture set,
# made with OpenCV (core + imgproc; Debian's split -dev packages ship no CMake config).
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_CORE_LIBRARY opencv_core REQUIRED)
find_library(OPENCV_IMGPROC_LIBRARY opencv_imgproc REQUIRED)
file(GLOB MJBENCH_PERTURBATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(mjbench_perturbations ${MJBENCH_PERTURBATION_SOURCES})
target_include_directories(mjbench_perturbations PUBLIC ${PROJECT_SOURCE_DIR})
mjbench_use_precompiled_headers(mjbench_perturbations LIBRARY)
target_include_directories(mjbench_perturbations SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(mjbench_perturbations PUBLIC mjbench_tasks PRIVATE ${OPENCV_IMGPROC_LIBRARY} ${OPENCV_CORE_LIBRARY})
