# zynqtag-detect: detection on images, videos and live input (OpenCV for
# reading them: for armhf, from the sysroot of `make armhf`; tests/armhf runs
# the armhf build under qemu-arm against the host's).
if(NOT OpenCV_FOUND)
  return()
endif()
add_executable(zynqtag-detect main.cpp pose_cli.cpp)
target_link_libraries(zynqtag-detect PRIVATE zynqtag zt_cli zt_media zt_warnings ${OpenCV_LIBS})
target_include_directories(zynqtag-detect PRIVATE ${OpenCV_INCLUDE_DIRS})
# the detect mode of zynqtag-bench compares with libapriltag
# (the library lib/src/detect found: the host's, or libapriltag3:armhf)
target_link_libraries(zynqtag-bench PRIVATE ${ZT_APRILTAG_LIB} zt_render)
target_include_directories(zynqtag-bench SYSTEM PRIVATE ${ZT_APRILTAG_INCLUDE})
zt_install_program(zynqtag-detect "AprilTag detection on pictures, videos and live input")
