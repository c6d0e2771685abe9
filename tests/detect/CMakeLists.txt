# Detector tests on rendered scenes, compared with ground truth and libapriltag.
# Host only (OpenCV, GoogleTest); the armhf detector is checked by tests/armhf.
if(ZT_CROSS_ARMHF)
  return()
endif()
add_library(zt_detect_scene STATIC scene.cpp)
target_link_libraries(zt_detect_scene PUBLIC zynqtag ${OpenCV_LIBS} apriltag apriltag-utils PRIVATE zt_warnings)
target_include_directories(zt_detect_scene SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} /usr/include/apriltag)

add_executable(zt-test-detect test_detect.cpp)
target_link_libraries(zt-test-detect PRIVATE zynqtag zt_detect_scene zt_warnings GTest::gtest_main)
target_compile_definitions(zt-test-detect PRIVATE ZT_DETECT_CLI="$<TARGET_FILE:zynqtag-detect>"
  ZT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
include(GoogleTest)
# Under ASan + UBSan all but the sweeps (more scenes, sizes and families
# through the functions the other tests run: the family sweep runs for
# tag36h11 and tagCircle21h7, a square and a circle layout) and DetectCli
# (zynqtag-detect, a program the sanitizer builds do not make); the worker
# pool's tests (Detect.WorkerPool*) under TSan as well.
set(zt_detect_threads Detect.WorkerPool*)
set(zt_detect_others Detect.NoiseAndBlur:Detect.SmallTagsDownTo15Pixels:Detect.PerspectiveUpTo60Degrees:Detect.NoFalsePositivesOnTagFreeImages:DetectCli.*)
foreach(f tag36h10 tag25h9 tag16h5 tagCircle49h12 tagStandard41h12 tagStandard52h13 tagCustom48h12)
  string(APPEND zt_detect_others ":All/Families.*/${f}")
endforeach()
gtest_discover_tests(zt-test-detect DISCOVERY_TIMEOUT 60
  TEST_FILTER "-${zt_detect_threads}:${zt_detect_others}" TEST_LIST zt_detect_tests)
zt_gtest_labels(zt_detect_tests detect asan)
gtest_discover_tests(zt-test-detect DISCOVERY_TIMEOUT 60
  TEST_FILTER "${zt_detect_threads}" TEST_LIST zt_detect_thread_tests)
zt_gtest_labels(zt_detect_thread_tests detect asan tsan)
gtest_discover_tests(zt-test-detect DISCOVERY_TIMEOUT 60
  TEST_FILTER "${zt_detect_others}" PROPERTIES LABELS detect)
if(NOT ZT_SANITIZE)
  add_dependencies(zt-test-detect zynqtag-detect)
endif()
add_dependencies(zt_asan_tests zt-test-detect)
add_dependencies(zt_tsan_tests zt-test-detect)

# rates on zt_render scenes against libapriltag (zt_apriltag_ref)
add_executable(zt-test-detect-rates test_render_rates.cpp)
target_link_libraries(zt-test-detect-rates PRIVATE zynqtag zt_apriltag_ref zt_warnings GTest::gtest_main)
gtest_discover_tests(zt-test-detect-rates DISCOVERY_TIMEOUT 60 PROPERTIES LABELS detect TIMEOUT 600)

# allocation counting replaces the global operator new/malloc: its own program
add_executable(zt-test-detect-alloc test_alloc.cpp)
target_link_libraries(zt-test-detect-alloc PRIVATE zynqtag zt_detect_scene zt_warnings GTest::gtest_main)
gtest_discover_tests(zt-test-detect-alloc DISCOVERY_TIMEOUT 60 PROPERTIES LABELS detect)

# zynqtag-detect end to end: JSON output, unreadable files, --draw
add_test(NAME detect.cli COMMAND ${CMAKE_COMMAND}
  -DDETECT=$<TARGET_FILE:zynqtag-detect> -DRENDER=$<TARGET_FILE:zynqtag-render>
  -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cmake)
set_tests_properties(detect.cli PROPERTIES LABELS detect)

# real camera frames (../shared/real) and degraded renders, libapriltag at
# quad_decimate 1 as the yardstick (tools/render/image_sets.hpp); DISABLED_
# tests are the detector's known gaps (docs/detector.md)
add_executable(zt-test-detect-real test_real.cpp)
target_link_libraries(zt-test-detect-real PRIVATE zynqtag zt_image_sets zt_apriltag_ref zt_warnings
  GTest::gtest_main)
gtest_discover_tests(zt-test-detect-real DISCOVERY_TIMEOUT 60 PROPERTIES LABELS detect TIMEOUT 600)

# false accepts on the negative set (photos and textures from Debian packages,
# fetched into the build folder's negatives/ by the fixture below)
add_test(NAME detect.fetch_negatives
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fetch_negatives.sh ${CMAKE_BINARY_DIR}/negatives)
set_tests_properties(detect.fetch_negatives PROPERTIES FIXTURES_SETUP negatives LABELS detect
  TIMEOUT 600)
add_executable(zt-test-detect-negatives test_negatives.cpp)
target_link_libraries(zt-test-detect-negatives PRIVATE zynqtag zt_image_sets zt_warnings
  GTest::gtest_main)
gtest_discover_tests(zt-test-detect-negatives DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS detect TIMEOUT 600 FIXTURES_REQUIRED negatives)
