# zt_render: ground truth vs libapriltag, sampler exactness, CLI. Host only.
if(ZT_CROSS_ARMHF)
  return()
endif()
add_executable(test_render test_render_truth.cpp test_render_exact.cpp test_render_effects.cpp
  test_render_camera.cpp)
target_link_libraries(test_render PRIVATE zt_apriltag_ref opencv_calib3d GTest::gtest_main
  zt_warnings)
include(GoogleTest)
gtest_discover_tests(test_render DISCOVERY_TIMEOUT 60 PROPERTIES LABELS render)

# The program itself, with every effect on; and a bad option must fail.
add_test(NAME render_cli COMMAND zynqtag-render -o ${CMAKE_CURRENT_BINARY_DIR}/cli.png
  --tag tag36h11,5,0.1,0,0,0.5,10,-20,30 --tag tagStandard41h12,3,0.05,0.1,0.05,0.6
  --camera 500,500,320,240,-0.1,0.01,0,0 --noise 2 --blur 0.7 --motion 3,30
  --gradient 0.3,-0.2 --occlude 10,10,60,60 --clutter 4 --margin 1
  --random-tags tag36h11,5,15,40,30 --occlude-sides 1,255 --shadow 0,0,200,480,0.5
  --vignette 0.3 --rolling 6 --shot 0.2 --jpeg 75)
add_test(NAME render_cli_bad_option COMMAND zynqtag-render -o ${CMAKE_CURRENT_BINARY_DIR}/bad.png
  --tag nofamily,1,0.1,0,0,1)
set_tests_properties(render_cli_bad_option PROPERTIES WILL_FAIL TRUE)
set_tests_properties(render_cli render_cli_bad_option PROPERTIES LABELS render)
