# The `seil` Python package: the pybind11 extension seil._seil (linked against the same libtorch
# as the rest of seil, so that tensors cross to Debian's python3-torch without copies) and the
# package's Python files, assembled in BUILD/python/seil; PYTHONPATH=BUILD/python imports it.
# Debian's interpreter, not whichever python3 is first on PATH: only it sees Debian's torch.
set(SEIL_PYTHON /usr/bin/python3 CACHE FILEPATH "The Python interpreter the seil module is built for")
set(Python_EXECUTABLE ${SEIL_PYTHON})
find_package(Python 3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG)
find_library(TORCH_PYTHON_LIBRARY torch_python HINTS ${TORCH_INSTALL_PREFIX}/lib)
if(NOT Python_FOUND OR NOT pybind11_FOUND OR NOT TORCH_PYTHON_LIBRARY)
  message(STATUS "seil Python module: not built (needs ${SEIL_PYTHON} with its headers, pybind11 and "
                 "libtorch_python; scripts/setup.sh installs them)")
  return()
endif()

set(package_dir ${PROJECT_BINARY_DIR}/python/seil)
pybind11_add_module(seil_python MODULE NO_EXTRAS
  buffer.cc
  common.cc
  data.cc
  env.cc
  jobs.cc
  module.cc
  observation.cc
  policy.cc
)
target_link_libraries(seil_python PRIVATE seil_jobs ${TORCH_PYTHON_LIBRARY})
set_target_properties(seil_python PROPERTIES
  OUTPUT_NAME _seil
  LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  # The symbols of the static seil libraries stay inside the module.
  CXX_VISIBILITY_PRESET hidden)

foreach(file __init__.py __init__.pyi py.typed)
  configure_file(seil/${file} ${package_dir}/${file} COPYONLY)
endforeach()

# One ctest test per pytest file (python_env_test for tests/test_env.py, ...), so that ctest -j
# spreads them; each collects its own two tiny demonstrations.
if(SEIL_BUILD_TESTS)
  foreach(name env data policy errors examples)
    add_test(NAME python_${name}_test
             COMMAND ${SEIL_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${name}.py
             WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
    set_tests_properties(python_${name}_test PROPERTIES
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SEIL_BINARY=$<TARGET_FILE:seil>;SEIL_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      TIMEOUT 300)
  endforeach()
endif()
