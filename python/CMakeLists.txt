# python/: the Python module `vapr` (pybind11 from Debian): the format library on NumPy arrays.
# Uses core/ and verify/ (the boundary set); built when pybind11 is found (scripts/setup installs
# it). Its test (tests/python) and benchmark (python/bench_ml_dtypes.py) run from the build tree.
if(VAPR_SANITIZE)
  return()  # a sanitized module would not load into an uninstrumented Python
endif()
set(PYBIND11_FINDPYTHON ON)
if(Python3_EXECUTABLE AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE ${Python3_EXECUTABLE})  # the set-up's venv, which has numpy and ml_dtypes
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "vapr: pybind11 not found, the Python module is not built")
  return()
endif()
pybind11_add_module(vapr_python vapr_module.cpp)
set_target_properties(vapr_python PROPERTIES OUTPUT_NAME vapr)
# The module is a shared object: the static libraries it links must be position-independent.
set_target_properties(vapr_core vapr_verify PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(vapr_python PRIVATE vapr::core vapr::verify)
# `cmake --install`: the module beside the library, for PYTHONPATH=<prefix>/lib/python3/site-packages.
install(TARGETS vapr_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/site-packages)
