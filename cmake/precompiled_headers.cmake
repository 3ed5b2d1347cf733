# Precompiled headers. Every source parses the same few heavy headers: Eigen's geometry module,
# nlohmann-json and GoogleTest take 2.5-3 s each to parse (GCC 12 and clang 14 alike), and parsing
# is more than half of a task test's compile. Precompiled once per kind of target and reused, they
# save 1-2.5 s of CPU per source (GCC 12 -O3, measured: a task test 7.1 -> 4.6 s, stack_blocks.cc
# 8.0 -> 6.9 s, tables.cc 4.1 -> 2.8 s); what is left is template instantiation and code generation.
#   mjbench_use_precompiled_headers(target LIBRARY)  static libraries (-fPIC), from mjbench_pch_library
#   mjbench_use_precompiled_headers(target TEST)     GoogleTest executables (-fPIE), from mjbench_pch_test
# A precompiled header serves only sources compiled with the same flags (-fPIC vs -fPIE differ;
# GCC warns with -Winvalid-pch, which -Werror makes fatal, and clang refuses it), hence one per
# kind. Sources built with other flags (libtorch's, libFuzzer's) do not use these.
# -DMJBENCH_PCH=OFF builds without them: every source must still include what it uses.
option(MJBENCH_PCH "Precompile the headers every source parses (Eigen, MuJoCo, nlohmann-json, GoogleTest)" ON)

set(MJBENCH_PCH_HEADERS
  <algorithm> <array> <cmath> <cstdint> <filesystem> <functional> <map> <memory> <optional>
  <random> <string> <string_view> <vector>
  <Eigen/Core> <Eigen/Geometry> <mujoco/mujoco.h> <nlohmann/json.hpp>)

if(MJBENCH_PCH)
  add_library(mjbench_pch_library STATIC ${CMAKE_CURRENT_LIST_DIR}/precompiled_headers.cc)
  target_link_libraries(mjbench_pch_library PRIVATE mjbench_mujoco Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_precompile_headers(mjbench_pch_library PRIVATE ${MJBENCH_PCH_HEADERS})
endif()

function(mjbench_use_precompiled_headers target kind)
  if(NOT MJBENCH_PCH)
    return()
  endif()
  if(kind STREQUAL "LIBRARY")
    target_precompile_headers(${target} REUSE_FROM mjbench_pch_library)
  elseif(kind STREQUAL "TEST")
    if(NOT TARGET mjbench_pch_test)
      # No definitions of its own: GCC refuses a header precompiled with a macro its user lacks.
      add_executable(mjbench_pch_test ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/precompiled_headers_main.cc)
      target_link_libraries(mjbench_pch_test PRIVATE mjbench_mujoco Eigen3::Eigen nlohmann_json::nlohmann_json
                                                     GTest::gtest)
      target_precompile_headers(mjbench_pch_test PRIVATE ${MJBENCH_PCH_HEADERS} <gtest/gtest.h>)
    endif()
    target_precompile_headers(${target} REUSE_FROM mjbench_pch_test)
  else()
    message(FATAL_ERROR "mjbench_use_precompiled_headers(${target} ${kind}): expected LIBRARY or TEST")
  endif()
endfunction()
