# planner library: IK, collision checking (FCL), motion planning (OMPL), execution.
#
# Debian 12's ompl.pc injects -std=c++11 and names Boost libraries that are not installed, so
# OMPL is found by hand; FCL's CMake package is fine.
find_library(OMPL_LIBRARY NAMES ompl REQUIRED)
find_path(OMPL_INCLUDE_DIR ompl/base/SpaceInformation.h PATH_SUFFIXES ompl-1.5 REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(Boost REQUIRED)

add_library(mjbench_planner
  action.cc
  collision.cc
  fcl_shapes.cc
  ik.cc
  motion.cc
  scratch.cc
  trajectory.cc
  volume_overlap.cc)
target_include_directories(mjbench_planner PUBLIC ${PROJECT_SOURCE_DIR})
mjbench_use_precompiled_headers(mjbench_planner LIBRARY)
target_include_directories(mjbench_planner SYSTEM PRIVATE ${OMPL_INCLUDE_DIR} ${Boost_INCLUDE_DIRS})
target_link_libraries(mjbench_planner PUBLIC mjbench_sim PRIVATE ${OMPL_LIBRARY} fcl)
