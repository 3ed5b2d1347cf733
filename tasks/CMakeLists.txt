# tasks library: the task interface, success conditions, the registry and the tasks themselves.
# Every .cc here is part of it, so adding a task is its file plus one line in registry.cc.
file(GLOB MJBENCH_TASK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/parts/*.cc)
add_library(mjbench_tasks ${MJBENCH_TASK_SOURCES})
target_include_directories(mjbench_tasks PUBLIC ${PROJECT_SOURCE_DIR})
mjbench_use_precompiled_headers(mjbench_tasks LIBRARY)
find_package(HDF5 REQUIRED COMPONENTS C)
target_link_libraries(mjbench_tasks PUBLIC mjbench_planner mjbench_sim PRIVATE ${HDF5_C_LIBRARIES})
target_include_directories(mjbench_tasks SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
