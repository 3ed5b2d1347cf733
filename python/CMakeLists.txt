# The Python module `mjbench` (pybind11; docs/python.md): build/python/mjbench.cpython-*.so, on the
# path with PYTHONPATH=build/python. Optional, as libtorch is: built when pybind11 and Python's
# development headers are found (Debian: pybind11-dev python3-dev; scripts/setup.sh installs them),
# or never with -DMJBENCH_WITH_PYTHON=OFF.
#
# The interpreter is Debian's /usr/bin/python3 where it exists: the one python3-numpy and
# python3-pytest serve. A python3 found first on PATH (pyenv, a venv) may lack numpy, and a module
# built for one interpreter does not import in another; -DPython3_EXECUTABLE=... picks another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the mjbench module is built for")
endif()
find_package(Python3 QUIET COMPONENTS Interpreter Development.Module OPTIONAL_COMPONENTS Development.Embed)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(mjbench_python_found OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(mjbench_python_found ON)
endif()
option(MJBENCH_WITH_PYTHON "Build the Python module mjbench (pybind11)" ${mjbench_python_found})
if(NOT MJBENCH_WITH_PYTHON)
  if(NOT mjbench_python_found)
    message(STATUS "mjbench: Python module OFF: needs pybind11 and Python 3's headers (Debian: apt-get install "
                   "pybind11-dev python3-dev), found Python3 '${Python3_FOUND}', pybind11 '${pybind11_FOUND}'")
  else()
    message(STATUS "mjbench: Python module OFF (MJBENCH_WITH_PYTHON)")
  endif()
  return()
endif()
if(NOT mjbench_python_found)
  message(FATAL_ERROR "MJBENCH_WITH_PYTHON=ON needs pybind11 and Python 3's headers (Debian: apt-get install "
                      "pybind11-dev python3-dev)")
endif()
message(STATUS "mjbench: Python module ON for ${Python3_EXECUTABLE} (${Python3_VERSION}): PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}")

# NO_EXTRAS: no link-time optimisation (the libraries it links are not built for it) and no strip.
pybind11_add_module(mjbench_python MODULE NO_EXTRAS module.cc observation_fields.cc)
set_target_properties(mjbench_python PROPERTIES OUTPUT_NAME mjbench LIBRARY_OUTPUT_DIRECTORY
                                                "${CMAKE_CURRENT_BINARY_DIR}" CXX_VISIBILITY_PRESET hidden)
target_link_libraries(mjbench_python PRIVATE mjbench_tasks)
target_include_directories(mjbench_python PRIVATE ${PROJECT_SOURCE_DIR})

# Python policies in `mjbench eval|sweep --policy python:FILE.py:Class` (python_policy.h): the CLI
# embeds the interpreter (libpython, Python3::Python) and registers such a policy by that name.
if(TARGET Python3::Python)
  add_library(mjbench_python_policy STATIC python_policy.cc observation_fields.cc)
  set_target_properties(mjbench_python_policy PROPERTIES CXX_VISIBILITY_PRESET hidden)
  target_include_directories(mjbench_python_policy PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(mjbench_python_policy PUBLIC mjbench_policy PRIVATE pybind11::embed Python3::Python)
  target_link_libraries(mjbench PRIVATE mjbench_python_policy)
  target_compile_definitions(mjbench PRIVATE MJBENCH_WITH_PYTHON=1)
else()
  message(STATUS "mjbench: no Python policies in mjbench eval/sweep: libpython (Python3 Development.Embed) not found")
endif()

# The pytest suite (python/tests/), one ctest entry; it needs numpy and pytest in that interpreter.
if(BUILD_TESTING)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest" RESULT_VARIABLE mjbench_pytest_missing
                  OUTPUT_QUIET ERROR_QUIET)
  if(mjbench_pytest_missing)
    message(WARNING "mjbench: the Python tests are not registered: ${Python3_EXECUTABLE} cannot import numpy and "
                    "pytest (Debian: apt-get install python3-numpy python3-pytest)")
  else()
    # -p no:cacheprovider and no bytecode: the run writes nothing into the source tree.
    add_test(NAME python_mjbench COMMAND ${Python3_EXECUTABLE} -B -m pytest -q -p no:cacheprovider
                                         ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    # MJBENCH_CLI: one test compares the module's episodes with `mjbench eval`'s records.
    set_tests_properties(python_mjbench PROPERTIES ENVIRONMENT
                         "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};MJBENCH_CLI=$<TARGET_FILE:mjbench>" TIMEOUT 600)
  endif()
  # The behaviour-cloning example (examples/behaviour_cloning/): demos -> train -> sweep at toy
  # scale through the CLI's Python policies, with Debian's python3-torch.
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import torch, h5py, numpy, pytest"
                  RESULT_VARIABLE mjbench_bc_missing OUTPUT_QUIET ERROR_QUIET)
  if(mjbench_bc_missing)
    message(WARNING "mjbench: the behaviour-cloning example's test (python_behaviour_cloning) is not registered: "
                    "${Python3_EXECUTABLE} cannot import torch, h5py, numpy and pytest (Debian: apt-get install "
                    "python3-torch python3-h5py python3-numpy python3-pytest)")
  elseif(NOT TARGET mjbench_python_policy)
    message(WARNING "mjbench: the behaviour-cloning example's test (python_behaviour_cloning) is not registered: "
                    "mjbench has no Python policies without libpython")
  else()
    add_test(NAME python_behaviour_cloning
             COMMAND ${Python3_EXECUTABLE} -B -m pytest -q -p no:cacheprovider
                     ${PROJECT_SOURCE_DIR}/examples/behaviour_cloning/test_behaviour_cloning.py)
    set_tests_properties(python_behaviour_cloning PROPERTIES ENVIRONMENT "MJBENCH_CLI=$<TARGET_FILE:mjbench>"
                                                             TIMEOUT 300)
  endif()
endif()
