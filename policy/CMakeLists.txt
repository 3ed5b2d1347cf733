# policy library: the policy interface, the registry and the built-in oracle and random policies.
add_library(mjbench_policy
  oracle_policy.cc
  policy.cc
  random_policy.cc
  registry.cc)
target_include_directories(mjbench_policy PUBLIC ${PROJECT_SOURCE_DIR})
mjbench_use_precompiled_headers(mjbench_policy LIBRARY)
target_link_libraries(mjbench_policy PUBLIC mjbench_planner mjbench_sim)

if(MJBENCH_WITH_TORCH)
  add_subdirectory(flow2act)
endif()
