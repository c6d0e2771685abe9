# Host tests of the accelerator API (CPU backend, V4L2 discovery and argument
# errors), the C API compiled as C, and the no-allocation steady state. The
# device paths run in the VM bench (tests/vm-accel, tests/vm/guest.d/accel.sh).
# The VM guest program (armhf, library only) builds in both builds.
add_subdirectory(vm)
if(ZT_CROSS_ARMHF)
  return()
endif()
add_executable(zt_test_accel test_accel_cpu.cpp)
target_link_libraries(zt_test_accel PRIVATE zynqtag zt_warnings GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(zt_test_accel PROPERTIES TIMEOUT 300)

add_executable(zt_test_accel_c_api test_c_api.c)
target_link_libraries(zt_test_accel_c_api PRIVATE zynqtag)
# zt_warnings carries C++-only flags; the C test takes the C subset.
target_compile_options(zt_test_accel_c_api PRIVATE -std=c99 -Wall -Wextra -Wshadow -Werror)
add_test(NAME accel.c_api COMMAND zt_test_accel_c_api)

add_executable(zt_test_accel_no_alloc test_no_alloc.cpp)
target_link_libraries(zt_test_accel_no_alloc PRIVATE zynqtag zt_warnings)
add_test(NAME accel.no_heap_allocation_steady_state COMMAND zt_test_accel_no_alloc)

# The benchmark runs (CPU here; the V4L2 rows appear where the device is): its
# exit status and its JSON rows both count (bench_runs.cmake).
if(TARGET zynqtag-bench)
  add_test(NAME accel.bench_runs COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:zynqtag-bench>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_runs.cmake)
endif()
