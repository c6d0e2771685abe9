# The Python module `zynqtag` (pybind11) over libzynqtag: the detector, pose,
# camera model and the accelerator's planes, numpy arrays in and out
# (README's Python section). Built when pybind11 and Python's headers are
# found; -DZT_PYTHON=ON makes them required, -DZT_PYTHON=OFF leaves it out.
# Not an option() with a cached default: a tree configured before
# pybind11-dev was installed picks the module up at its next configure.
if(DEFINED ZT_PYTHON AND NOT ZT_PYTHON)
  message(STATUS "Python module: off (ZT_PYTHON=OFF)")
  return()
endif()

# Debian's python3 (the one python3-numpy and python3-apriltag install for, and
# whose dist-packages `make install` targets), not whichever python3 comes
# first on PATH; -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
set(zt_python_missing "pybind11 and Python's headers (Debian: apt-get install pybind11-dev python3-dev python3-numpy; make test's set-up installs them)")
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  if(ZT_PYTHON)
    message(FATAL_ERROR "ZT_PYTHON=ON needs ${zt_python_missing}")
  endif()
  message(STATUS "Python module: off, it needs ${zt_python_missing}")
  return()
endif()
message(STATUS "Python module: on, for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

# NO_EXTRAS: no LTO or stripping; the module is glue, the work is in libzynqtag.
pybind11_add_module(zt_python MODULE NO_EXTRAS
  module.cpp arrays.cpp detector.cpp pose.cpp planes.cpp)
target_link_libraries(zt_python PRIVATE zynqtag zt_warnings)
target_compile_definitions(zt_python PRIVATE ZT_VERSION="${PROJECT_VERSION}")
# build/python/zynqtag.<ext>: tests put build/python on PYTHONPATH.
set_target_properties(zt_python PROPERTIES OUTPUT_NAME zynqtag
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)

# Installed where Debian's python3 looks for packages of that prefix:
# lib/python3/dist-packages (/usr/lib/python3/dist-packages for --prefix /usr;
# for /usr/local Debian's python3 reads lib/python3.X/dist-packages instead,
# give that as ZT_PYTHON_INSTALL_DIR). Relative to the install prefix, and the
# module finds libzynqtag through an $ORIGIN-relative RPATH, so an install
# into any --prefix imports with PYTHONPATH alone.
set(ZT_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
  "where `make install` puts the Python module (relative to the prefix)")
if(IS_ABSOLUTE "${ZT_PYTHON_INSTALL_DIR}")
  set(zt_python_rpath ${CMAKE_INSTALL_FULL_LIBDIR})
else()
  file(RELATIVE_PATH zt_python_rel /${ZT_PYTHON_INSTALL_DIR} /${CMAKE_INSTALL_LIBDIR})
  set(zt_python_rpath "$ORIGIN/${zt_python_rel}")
endif()
set_target_properties(zt_python PROPERTIES INSTALL_RPATH "${zt_python_rpath}")
install(TARGETS zt_python LIBRARY DESTINATION ${ZT_PYTHON_INSTALL_DIR})

# tests/python runs the module's tests with this interpreter.
set(ZT_PYTHON_MODULE_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
set(ZT_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
