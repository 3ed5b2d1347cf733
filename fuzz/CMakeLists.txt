# libFuzzer targets for the readers of outside input (-DMJBENCH_FUZZ=ON; scripts/fuzz.sh
# builds and runs them, scripts/sanitize.sh in build-asan/ with ASan + UBSan). Each target compiles
# the reader's own sources again with libFuzzer's coverage instrumentation and takes the rest from
# the libraries, which stay as they are. Seed corpora: fuzz/corpus/<target>/.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(MJBENCH_FUZZ_COMPILE -fsanitize=fuzzer)
  set(MJBENCH_FUZZ_LINK -fsanitize=fuzzer)
elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # libtorch 1.13's headers do not compile with clang-14 in C++20 (ATen/core/List.h instantiates
  # std::vector<c10::IValue> while IValue is incomplete), so the checkpoint target is built with
  # GCC: its comparisons instrumented (-fsanitize-coverage=trace-cmp, which libFuzzer takes with
  # -use_value_profile=1; GCC has no edge coverage that libFuzzer 14 reads), linked with clang's
  # libFuzzer runtime.
  execute_process(COMMAND clang-14 --print-runtime-dir OUTPUT_VARIABLE MJBENCH_CLANG_RUNTIME_DIR
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_file(MJBENCH_LIBFUZZER libclang_rt.fuzzer-x86_64.a PATHS ${MJBENCH_CLANG_RUNTIME_DIR} NO_DEFAULT_PATH REQUIRED)
  set(MJBENCH_FUZZ_COMPILE -fsanitize-coverage=trace-cmp)
  set(MJBENCH_FUZZ_LINK ${MJBENCH_LIBFUZZER})
else()
  message(FATAL_ERROR "MJBENCH_FUZZ=ON needs clang's libFuzzer: configure with "
                      "-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14")
endif()

# mjbench_fuzz(NAME HARNESS SOURCES <reader sources> LIBS <libraries>): the executable fuzz_NAME.
function(mjbench_fuzz name harness)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  set(sources)
  foreach(s ${F_SOURCES})
    list(APPEND sources ${PROJECT_SOURCE_DIR}/${s})
  endforeach()
  add_executable(fuzz_${name} ${harness} ${sources})
  target_compile_options(fuzz_${name} PRIVATE ${MJBENCH_FUZZ_COMPILE})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS} ${MJBENCH_FUZZ_LINK})
endfunction()

mjbench_fuzz(protocol protocol_fuzz.cc SOURCES benchmark/protocol.cc LIBS mjbench_benchmark)
target_compile_definitions(fuzz_protocol PRIVATE MJBENCH_PROTOCOL_DIR="${PROJECT_SOURCE_DIR}/benchmark/protocols")

mjbench_fuzz(record record_fuzz.cc SOURCES benchmark/record.cc LIBS mjbench_benchmark)
target_compile_definitions(fuzz_record PRIVATE MJBENCH_VERSION="${PROJECT_VERSION}")

find_package(HDF5 REQUIRED COMPONENTS C)
foreach(target demo demo_image)
  mjbench_fuzz(${target} ${target}_fuzz.cc SOURCES tasks/demo.cc LIBS mjbench_tasks ${HDF5_C_LIBRARIES})
  target_include_directories(fuzz_${target} SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
endforeach()

mjbench_fuzz(urdf_import urdf_import_fuzz.cc SOURCES sim/urdf_import.cc
             LIBS mjbench_sim PkgConfig::URDFDOM assimp::assimp)
target_compile_definitions(fuzz_urdf_import PRIVATE MJBENCH_FUZZ_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

# Torch-free: the header reader that ReadSafetensors runs first.
mjbench_fuzz(safetensors safetensors_fuzz.cc SOURCES policy/flow2act/safetensors_header.cc)

# The seed writer for the HDF5 corpus (not a fuzz target): fuzz_make_seeds fuzz/corpus/demo_image.
add_executable(fuzz_make_seeds make_seeds.cc)
target_link_libraries(fuzz_make_seeds PRIVATE mjbench_tasks)

# The checkpoint reader needs libtorch: only in a build with it (scripts/fuzz.sh checkpoint, GCC).
if(MJBENCH_WITH_TORCH)
  mjbench_fuzz(checkpoint checkpoint_fuzz.cc SOURCES policy/flow2act/checkpoint.cc LIBS mjbench_flow2act)
  target_include_directories(fuzz_checkpoint SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  add_executable(fuzz_make_torch_seeds make_torch_seeds.cc)
  target_link_libraries(fuzz_make_torch_seeds PRIVATE mjbench_flow2act)
endif()
