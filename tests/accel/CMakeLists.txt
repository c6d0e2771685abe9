# Host tests of the accelerator API (CPU backend, V4L2 discovery and argument
# errors), the C API compiled as C, the no-allocation steady state, and the
# MJPEG decoder and capture format choice. The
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

# MJPEG cameras without a camera: the JPEG decoder on ../shared/real against
# OpenCV, corrupt frames, the format choice on made-up format lists; its
# steady state allocation-free (every malloc counted, libjpeg's included).
set(zt_real_dir ${PROJECT_SOURCE_DIR}/../shared/real)
add_executable(zt_test_jpeg test_jpeg.cpp)
# (libjpeg's encoder makes the 4:2:2 / 4:2:0 / 4:4:4 / gray camera frames)
pkg_check_modules(ZT_TEST_LIBJPEG IMPORTED_TARGET libjpeg)
target_link_libraries(zt_test_jpeg PRIVATE zynqtag zt_warnings GTest::gtest_main ${OpenCV_LIBS})
if(ZT_TEST_LIBJPEG_FOUND)
  target_link_libraries(zt_test_jpeg PRIVATE PkgConfig::ZT_TEST_LIBJPEG)
  target_compile_definitions(zt_test_jpeg PRIVATE ZT_TEST_LIBJPEG=1)
endif()
target_include_directories(zt_test_jpeg SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(zt_test_jpeg PRIVATE ZT_REAL_DIR="${zt_real_dir}")
gtest_discover_tests(zt_test_jpeg DISCOVERY_TIMEOUT 60 PROPERTIES LABELS accel TIMEOUT 300)
if(NOT ZT_SANITIZE)
  add_executable(zt_test_jpeg_no_alloc test_jpeg_no_alloc.cpp)
  target_link_libraries(zt_test_jpeg_no_alloc PRIVATE zynqtag zt_warnings ${OpenCV_LIBS})
  target_include_directories(zt_test_jpeg_no_alloc SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(zt_test_jpeg_no_alloc PRIVATE ZT_REAL_DIR="${zt_real_dir}")
  add_test(NAME accel.jpeg_no_heap_allocation_steady_state COMMAND zt_test_jpeg_no_alloc)
  set_tests_properties(accel.jpeg_no_heap_allocation_steady_state PROPERTIES LABELS accel
    TIMEOUT 300 PASS_REGULAR_EXPRESSION "PASS")
endif()

# The benchmark runs (CPU here; the V4L2 rows appear where the device is): its
# exit status and its JSON rows both count (bench_runs.cmake).
if(TARGET zynqtag-bench)
  add_test(NAME accel.bench_runs COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:zynqtag-bench>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_runs.cmake)
  set_tests_properties(accel.bench_runs PROPERTIES LABELS accel)
endif()
