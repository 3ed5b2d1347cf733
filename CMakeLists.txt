cmake_minimum_required(VERSION 3.22)
project(mjbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(MJBENCH_WERROR "Treat warnings as errors" OFF)
option(MJBENCH_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
# MuJoCo 2.2's GL loader picks the first backend it finds in the process, so a binary links
# exactly one of them (README.md): OSMesa works everywhere, EGL pays only on a GPU.
set(MJBENCH_GL "osmesa" CACHE STRING "Off-screen GL backend: osmesa or egl")
set_property(CACHE MJBENCH_GL PROPERTY STRINGS osmesa egl)

add_compile_options(-Wall -Wextra)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports std::string members of default-constructed aggregates as "maybe uninitialized"
  # at -O2 (a known false positive in libstdc++'s SSO code); it would make -Werror builds fail.
  add_compile_options(-Wno-maybe-uninitialized)
endif()
if(MJBENCH_WERROR)
  add_compile_options(-Werror)
endif()

# Debian's mujocoConfig.cmake points at qhull headers that are not installed (and not needed):
# find the library and header directly.
find_library(MUJOCO_LIBRARY NAMES mujoco REQUIRED)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
add_library(mjbench_mujoco INTERFACE)
target_link_libraries(mjbench_mujoco INTERFACE ${MUJOCO_LIBRARY})
target_include_directories(mjbench_mujoco INTERFACE ${MUJOCO_INCLUDE_DIR})
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)
# Debian's libtorch 1.13 (CPU), for Flow2Act (policy/flow2act, the only code that includes it) and
# `mjbench train`. The harness (sim, planner, tasks, benchmark, results, the CLI with the oracle,
# random and any policy without Torch) builds without it: -DMJBENCH_WITH_TORCH=OFF. By default it
# is on when Torch is found.
find_package(Torch QUIET)
option(MJBENCH_WITH_TORCH "Build Flow2Act (libtorch) and mjbench train" ${TORCH_FOUND})
if(MJBENCH_WITH_TORCH)
  find_package(Torch REQUIRED)
endif()
message(STATUS "mjbench: Flow2Act and mjbench train ${MJBENCH_WITH_TORCH} (MJBENCH_WITH_TORCH)")
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
if(MJBENCH_GL STREQUAL "egl")
  pkg_check_modules(GLBACKEND REQUIRED IMPORTED_TARGET egl)
elseif(MJBENCH_GL STREQUAL "osmesa")
  pkg_check_modules(GLBACKEND REQUIRED IMPORTED_TARGET osmesa)
else()
  message(FATAL_ERROR "MJBENCH_GL='${MJBENCH_GL}': expected osmesa or egl")
endif()

# Where the project's own assets live; binaries also accept MJBENCH_ASSETS at run time.
set(MJBENCH_ASSET_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")

include(cmake/precompiled_headers.cmake)

add_subdirectory(sim)
add_subdirectory(planner)
add_subdirectory(tasks)
add_subdirectory(perturbations)
add_subdirectory(policy)
add_subdirectory(benchmark)
add_subdirectory(results)
add_subdirectory(cli)
add_subdirectory(bench)
add_subdirectory(tools)

if(MJBENCH_FUZZ)
  add_subdirectory(fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# The Python module mjbench (python/, docs/python.md): optional, built when pybind11 and Python's
# headers are found. After the tests, since it registers its pytest run with ctest.
add_subdirectory(python)
