# The `vild` Python module (issue 35): pybind11 over the C++ envs, datasets and policies. Built into
# <build>/python/vild, so that PYTHONPATH=<build>/python makes `import vild` work without installing anything.
# Debian's python3 (the one python3-numpy and python3-pytest belong to), not whatever python3 comes first in PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(WARNING "VILD_PYTHON: pybind11 not found (scripts/setup.sh installs pybind11-dev); no Python module")
  return()
endif()

pybind11_add_module(_vild NO_EXTRAS src/module.cc src/envs.cc src/data.cc src/policy.cc src/train.cc)
target_link_libraries(_vild PRIVATE vild_learn vild_methods vild_data vild_env)
target_compile_definitions(_vild PRIVATE VILD_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
set_target_properties(_vild PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/vild)
vild_set_warnings(_vild)

# The package's Python files, copied next to the extension at every build (when they changed).
set(VILD_PY_FILES vild/__init__.py vild/data.py)
set(copy_commands)
foreach(f ${VILD_PY_FILES})
  list(APPEND copy_commands COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${f}
       ${CMAKE_BINARY_DIR}/python/${f})
endforeach()
add_custom_target(vild_python_files ALL ${copy_commands})
add_dependencies(_vild vild_python_files)

if(VILD_BUILD_TESTS)
  add_executable(vild_env_trace tests/env_trace.cc)
  target_link_libraries(vild_env_trace PRIVATE vild_env)
  vild_set_warnings(vild_env_trace)
  add_test(NAME python.Pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.Pytest PROPERTIES LABELS python TIMEOUT 600
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;VILD_BIN=$<TARGET_FILE:vild>;VILD_ENV_TRACE=$<TARGET_FILE:vild_env_trace>;VILD_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
