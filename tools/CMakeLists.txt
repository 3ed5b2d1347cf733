# Analysis tools: programs that measure a trained model or recorded data and print what they find
# (speed programs are in bench/). flow2act_action_error needs Flow2Act, hence libtorch.
if(MJBENCH_WITH_TORCH)
  add_executable(flow2act_action_error flow2act_action_error.cc)
  target_link_libraries(flow2act_action_error PRIVATE mjbench_flow2act)
endif()
