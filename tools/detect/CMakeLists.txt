# zynqtag-detect: detection on images, videos and live input (OpenCV for
# reading them, so host only; the armhf detector is exercised by tests/armhf).
if(ZT_CROSS_ARMHF)
  return()
endif()
add_executable(zynqtag-detect main.cpp pose_cli.cpp)
target_link_libraries(zynqtag-detect PRIVATE zynqtag zt_cli zt_media zt_warnings ${OpenCV_LIBS})
target_include_directories(zynqtag-detect PRIVATE ${OpenCV_INCLUDE_DIRS})
# the detect mode of zynqtag-bench compares with libapriltag
target_link_libraries(zynqtag-bench PRIVATE apriltag zt_render)
target_include_directories(zynqtag-bench SYSTEM PRIVATE /usr/include/apriltag)
zt_install_program(zynqtag-detect "AprilTag detection on pictures, videos and live input")
