# Analysis tools: programs that measure a trained model or recorded data and print what they find
# (speed programs are in bench/). Both need Flow2Act, hence libtorch.
if(MJBENCH_WITH_TORCH)
  add_executable(flow2act_action_error flow2act_action_error.cc)
  target_link_libraries(flow2act_action_error PRIVATE mjbench_flow2act)
  add_executable(flow2act_token_count flow2act_token_count.cc)
  target_link_libraries(flow2act_token_count PRIVATE mjbench_flow2act)
endif()
