# perturbations library: COLOSSEUM's factor names and parsing, and the interface through which a
# factor edits an episode's scene (factor.h). Every .cc here is part of it.
file(GLOB MJBENCH_PERTURBATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(mjbench_perturbations ${MJBENCH_PERTURBATION_SOURCES})
target_include_directories(mjbench_perturbations PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mjbench_perturbations PUBLIC mjbench_tasks)
