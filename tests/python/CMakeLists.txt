# The Python module's tests (unittest, Debian's python3 and numpy), run on the
# build tree's module; python3-apriltag, Debian's own binding of libapriltag,
# is the yardstick on the real frames. Skipped with the module (ZT_PYTHON).
if(ZT_CROSS_ARMHF)
  return()
endif()
if(NOT TARGET zt_python)
  # said as a skip, not left out (docs/testing.md)
  add_test(NAME python.module_not_built COMMAND sh -c
    "echo 'the Python module is not built (ZT_PYTHON=OFF, or no pybind11-dev/python3-dev)'; exit 77")
  set_tests_properties(python.module_not_built PROPERTIES LABELS python SKIP_RETURN_CODE 77)
  return()
endif()
add_executable(zt-test-to-pgm to_pgm.cpp)
target_link_libraries(zt-test-to-pgm PRIVATE zt_media zt_warnings)

set(zt_py_env
  PYTHONPATH=${ZT_PYTHON_MODULE_DIR}
  ZT_BIN=${CMAKE_BINARY_DIR}/bin
  ZT_REAL_DIR=${PROJECT_SOURCE_DIR}/../shared/real
  ZT_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/out)
foreach(t detector pose planes real)
  add_test(NAME python.${t}
    COMMAND ${ZT_PYTHON_EXECUTABLE} -B ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py)
  set_tests_properties(python.${t} PROPERTIES LABELS python ENVIRONMENT "${zt_py_env}"
    TIMEOUT 600 SKIP_RETURN_CODE 77)
endforeach()

# `make install` gives an importable module: cmake --install into a temporary
# prefix, then import it from there with PYTHONPATH alone (no LD_LIBRARY_PATH:
# its RPATH finds the installed libzynqtag).
add_test(NAME python.install_imports
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_imports.sh ${CMAKE_BINARY_DIR}
          ${ZT_PYTHON_EXECUTABLE})
set_tests_properties(python.install_imports PROPERTIES LABELS python TIMEOUT 300)
