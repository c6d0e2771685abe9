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
# Under both sanitizers: the CPU backend's pipeline runs on a worker thread.
# The sweep of sizes, strides and sigmas calls process() on the caller's
# thread only: under ASan alone.
set(zt_accel_sync AccelCpu.SyncMatchesReferenceAcrossSizesStridesSigmas)
gtest_discover_tests(zt_test_accel DISCOVERY_TIMEOUT 60 TEST_FILTER "-${zt_accel_sync}"
  TEST_LIST zt_test_accel_tests PROPERTIES TIMEOUT 300)
zt_gtest_labels(zt_test_accel_tests accel asan tsan)
gtest_discover_tests(zt_test_accel DISCOVERY_TIMEOUT 60 TEST_FILTER "${zt_accel_sync}"
  TEST_LIST zt_test_accel_sync_tests PROPERTIES TIMEOUT 300)
zt_gtest_labels(zt_test_accel_sync_tests accel asan)

add_executable(zt_test_accel_c_api test_c_api.c)
target_link_libraries(zt_test_accel_c_api PRIVATE zynqtag)
# zt_warnings carries C++-only flags; the C test takes the C subset.
target_compile_options(zt_test_accel_c_api PRIVATE -std=c99 -Wall -Wextra -Wshadow -Werror)
add_test(NAME accel.c_api COMMAND zt_test_accel_c_api)

add_executable(zt_test_accel_no_alloc test_no_alloc.cpp)
target_link_libraries(zt_test_accel_no_alloc PRIVATE zynqtag zt_warnings)
add_test(NAME accel.no_heap_allocation_steady_state COMMAND zt_test_accel_no_alloc)
# The no-allocation test under ASan only: its 90 frames of 640x480 through the
# pixel loops are the slowest test under TSan, on the pipeline AccelCpu.* runs.
set_tests_properties(accel.c_api PROPERTIES LABELS "accel;asan;tsan")
set_tests_properties(accel.no_heap_allocation_steady_state PROPERTIES LABELS "accel;asan")
add_dependencies(zt_asan_tests zt_test_accel zt_test_accel_c_api zt_test_accel_no_alloc)
add_dependencies(zt_tsan_tests zt_test_accel zt_test_accel_c_api)

# The benchmark runs (CPU here; the V4L2 rows appear where the device is): its
# exit status and its JSON rows both count (bench_runs.cmake).
if(TARGET zynqtag-bench)
  add_test(NAME accel.bench_runs COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:zynqtag-bench>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_runs.cmake)
  set_tests_properties(accel.bench_runs PROPERTIES LABELS accel)
endif()
