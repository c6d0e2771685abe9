# Pose: unit tests (synthetic corners, calibration files, bundles, bad input),
# the thesis's 33 cases, and a randomized comparison with apriltag 3 and
# OpenCV. Host only (renderer, libapriltag, OpenCV).
if(ZT_CROSS_ARMHF)
  return()
endif()
include(GoogleTest)
add_executable(test_pose_thesis test_pose_thesis.cpp)
target_link_libraries(test_pose_thesis PRIVATE zt_pose_eval GTest::gtest_main zt_warnings)
target_compile_definitions(test_pose_thesis PRIVATE
  ZT_THESIS_CASES="${CMAKE_CURRENT_SOURCE_DIR}/thesis_cases.txt")
gtest_discover_tests(test_pose_thesis DISCOVERY_TIMEOUT 60 TEST_LIST test_pose_thesis_tests)
zt_gtest_labels(test_pose_thesis_tests pose asan)

add_executable(test_pose_unit test_pose_unit.cpp)
target_link_libraries(test_pose_unit PRIVATE zynqtag opencv_core opencv_calib3d GTest::gtest_main
  zt_warnings)
target_include_directories(test_pose_unit PRIVATE ${OpenCV_INCLUDE_DIRS})
gtest_discover_tests(test_pose_unit DISCOVERY_TIMEOUT 60 TEST_LIST test_pose_unit_tests)
zt_gtest_labels(test_pose_unit_tests pose asan)
add_dependencies(zt_asan_tests test_pose_thesis test_pose_unit)

add_executable(test_pose_random test_pose_random.cpp)
target_link_libraries(test_pose_random PRIVATE zt_pose_eval GTest::gtest_main zt_warnings)
gtest_discover_tests(test_pose_random DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS pose)

add_executable(test_pose_cli test_pose_cli.cpp)
target_link_libraries(test_pose_cli PRIVATE opencv_core GTest::gtest_main zt_warnings)
target_include_directories(test_pose_cli PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_pose_cli PRIVATE ZT_RENDER_BIN="$<TARGET_FILE:zynqtag-render>"
  ZT_DETECT_BIN="$<TARGET_FILE:zynqtag-detect>")
add_dependencies(test_pose_cli zynqtag-render zynqtag-detect)
gtest_discover_tests(test_pose_cli DISCOVERY_TIMEOUT 60 PROPERTIES LABELS pose)

# steady-state heap allocations of the pose paths (interposes malloc: its own program)
add_executable(test_pose_alloc test_pose_alloc.cpp)
target_link_libraries(test_pose_alloc PRIVATE zynqtag zt_detect_scene GTest::gtest_main zt_warnings)
gtest_discover_tests(test_pose_alloc DISCOVERY_TIMEOUT 60 PROPERTIES LABELS pose)
