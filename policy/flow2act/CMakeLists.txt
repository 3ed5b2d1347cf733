# Flow2Act (the Flow2Act paper's Sections III-C..F; docs/flow2act.md) in libtorch. Every source
# here includes torch; nothing outside this folder does (register.h and the CLI see plain C++ only).
#
# flow2act_torch_library(NAME SOURCES...): a static library on libtorch with torch's headers as
# system headers (they are not -Wextra clean) and one shared precompiled torch header.
function(flow2act_torch_library name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_include_directories(${name} SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
  target_link_libraries(${name} PUBLIC ${TORCH_LIBRARIES})
  # libtorch's header takes ~15 s to parse: the first library precompiles it, the rest reuse that
  # (same flags: all four are built the same way).
  if(NOT TARGET flow2act_ssd OR name STREQUAL "flow2act_ssd")
    target_precompile_headers(${name} PRIVATE <torch/torch.h>)
  else()
    target_precompile_headers(${name} REUSE_FROM flow2act_ssd)
  endif()
endfunction()

# Pieces that depend on nothing else of the project (each testable alone).
flow2act_torch_library(flow2act_ssd ssd.cc)
flow2act_torch_library(flow2act_meanflow meanflow.cc)
flow2act_torch_library(flow2act_radio radio.cc safetensors.cc safetensors_header.cc)

# The registry's entries for flow2act and flowmatch, and the loader of the module below: plain C++,
# what the mjbench CLI links in place of the library (register.h says why).
add_library(mjbench_flow2act_loader STATIC loader.cc policy_infos.cc)
target_include_directories(mjbench_flow2act_loader PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mjbench_flow2act_loader PUBLIC mjbench_policy PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(mjbench_flow2act_loader PRIVATE
  MJBENCH_FLOW2ACT_MODULE="$<TARGET_FILE:mjbench_flow2act_module>")

# The policy: model, inputs, backbone, training, checkpoints and the registered flow2act/flowmatch policies.
flow2act_torch_library(mjbench_flow2act
  backbone.cc checkpoint.cc config.cc distributed.cc flow2act_policy.cc geometry.cc inputs.cc model.cc points.cc
  trainer.cc)
target_link_libraries(mjbench_flow2act PUBLIC flow2act_ssd flow2act_meanflow flow2act_radio
  mjbench_flow2act_loader mjbench_policy mjbench_tasks nlohmann_json::nlohmann_json)

# Data-parallel training (distributed.cc): libtorch's c10d Gloo process group. Debian's libtorch has it
# compiled in, but its header includes Gloo's headers, which come with libgloo-dev (and the Gloo target,
# which also links libgloo itself for what those headers inline).
find_package(Gloo CONFIG QUIET)
if(NOT Gloo_FOUND)
  message(FATAL_ERROR "mjbench: Gloo's CMake package was not found; install Debian 12's libgloo-dev "
                      "(scripts/setup.sh does), or configure with -DMJBENCH_WITH_TORCH=OFF")
endif()
target_link_libraries(mjbench_flow2act PRIVATE gloo)

# The library and libtorch as one shared module for the CLI (register.h, module.cc): the static
# libraries inside it keep their symbols to themselves (--exclude-libs), so the module exports only
# its entry point.
add_library(mjbench_flow2act_module MODULE module.cc)
target_link_libraries(mjbench_flow2act_module PRIVATE mjbench_flow2act)
target_link_options(mjbench_flow2act_module PRIVATE -Wl,--exclude-libs,ALL)
