# Tests of the pixel front's one definition and its CPU backends.
add_executable(zt_planes_selfcheck planes_selfcheck.cpp)
target_link_libraries(zt_planes_selfcheck PRIVATE zynqtag zt_warnings)
if(ZT_CROSS_ARMHF)
  return()
endif()
add_executable(zt_test_planes test_pixel_math.cpp test_backends.cpp test_accuracy_opencv.cpp)
target_link_libraries(zt_test_planes PRIVATE zynqtag zt_warnings GTest::gtest_main ${OpenCV_LIBS})
target_include_directories(zt_test_planes PRIVATE ${OpenCV_INCLUDE_DIRS})
# The exhaustive sweeps run at -O2 even in debug builds: 66.6 million gradient pairs.
target_compile_options(zt_test_planes PRIVATE -O2)
include(GoogleTest)
# Under ASan + UBSan all but the exhaustive sweep: its 66.6 million pairs run
# the functions SinglePlaneFormsWithinDocumentedBounds samples, for minutes.
set(zt_planes_sweep PixelMath.PolarWithinDocumentedBoundsExhaustive)
gtest_discover_tests(zt_test_planes DISCOVERY_TIMEOUT 60 TEST_FILTER "-${zt_planes_sweep}"
  TEST_LIST zt_planes_tests PROPERTIES TIMEOUT 600)
zt_gtest_labels(zt_planes_tests planes asan)
gtest_discover_tests(zt_test_planes DISCOVERY_TIMEOUT 60 TEST_FILTER "${zt_planes_sweep}"
  PROPERTIES TIMEOUT 600 LABELS planes)
add_dependencies(zt_asan_tests zt_test_planes)

# zt_polar's constants follow from their definitions (minimax fits, scaled).
find_program(ZT_PYTHON3 python3 REQUIRED)
add_test(NAME planes.polar_constants_derived
  COMMAND ${ZT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/fit_polar_constants.py
          ${PROJECT_SOURCE_DIR}/include/zynqtag/pixel.h)

# The optimized backend is "code the compiler provably vectorizes": compile it
# with the vectorizer's report and require every marked loop to be vectorized.
add_test(NAME planes.optimized_loops_vectorize
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_vectorized.sh ${CMAKE_CXX_COMPILER}
          ${PROJECT_SOURCE_DIR}/lib/src/planes/planes_optimized.cpp
          -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_SOURCE_DIR}/lib/include)

# ... in 16-bit lanes throughout: a loop that vectorizes with widened 32-bit
# lanes runs at half the width (x86-64 AVX2/AVX-512 clones, and NEON below).
add_test(NAME planes.optimized_lanes_16bit
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_lane_width.sh x86 ${CMAKE_CXX_COMPILER}
          ${PROJECT_SOURCE_DIR}/lib/src/planes/planes_optimized.cpp
          -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_SOURCE_DIR}/lib/include)

# The armhf (NEON) build gives the same planes as the host: `make test` cross-builds
# into build-armhf/ before ctest runs; the binary runs under qemu-arm user mode.
set(ZT_ARMHF_TESTS_BIN ${PROJECT_SOURCE_DIR}/build-armhf/tests/bin CACHE PATH "the armhf build's test programs (make armhf)")
add_test(NAME planes.armhf_matches_host
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/armhf_matches_host.sh $<TARGET_FILE:zt_planes_selfcheck>
          ${ZT_ARMHF_TESTS_BIN}/zt_planes_selfcheck ${zt_armhf_sysroot_lib})

# ... and for the Cortex-A9's NEON with the armhf cross compiler.
find_program(ZT_ARM_CXX arm-linux-gnueabihf-g++ REQUIRED)
add_test(NAME planes.optimized_loops_vectorize_neon
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_vectorized.sh ${ZT_ARM_CXX}
          ${PROJECT_SOURCE_DIR}/lib/src/planes/planes_optimized.cpp
          -mcpu=cortex-a9 -mfpu=neon -mfloat-abi=hard
          -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_SOURCE_DIR}/lib/include)
add_test(NAME planes.optimized_lanes_16bit_neon
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_lane_width.sh neon ${ZT_ARM_CXX}
          ${PROJECT_SOURCE_DIR}/lib/src/planes/planes_optimized.cpp
          -mcpu=cortex-a9 -mfpu=neon -mfloat-abi=hard
          -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_SOURCE_DIR}/lib/include)
