# The detector on armhf: zt-detect-scenes is built by both the host build and
# `make armhf` (build-armhf/); the host test renders scenes, runs the host
# program and the armhf one under qemu-arm (user mode) and requires the same
# detections (ids and hamming equal, corners within 1e-3 px: libm's last bits
# may differ between the two C libraries).
add_executable(zt-detect-scenes detect_scenes.cpp)
target_link_libraries(zt-detect-scenes PRIVATE zynqtag zt_warnings)
if(ZT_CROSS_ARMHF)
  return()
endif()
set(ZT_ARMHF_BUILD_DIR ${PROJECT_SOURCE_DIR}/build-armhf CACHE PATH "the `make armhf` build directory")
find_program(ZT_QEMU_ARM qemu-arm)
add_test(NAME armhf.detect_same_as_host COMMAND ${CMAKE_COMMAND}
  -DHOST=$<TARGET_FILE:zt-detect-scenes> -DARM=${ZT_ARMHF_BUILD_DIR}/tests/bin/zt-detect-scenes
  -DARMLIB=${ZT_ARMHF_BUILD_DIR}/lib -DSYSROOTLIB=${zt_armhf_sysroot_lib} -DQEMU=${ZT_QEMU_ARM} -DRENDER=$<TARGET_FILE:zynqtag-render>
  -DOUT=${CMAKE_CURRENT_BINARY_DIR}/scenes -P ${CMAKE_CURRENT_SOURCE_DIR}/compare.cmake)
set_tests_properties(armhf.detect_same_as_host PROPERTIES LABELS "detect;armhf" TIMEOUT 600)

# The programs on armhf: zynqtag-detect, -planes, -bench and -track of the
# `make armhf` build (OpenCV from its sysroot of Debian's armhf packages) run
# under qemu-arm on the same frames as the host's, and must give the same
# results: the same JSON but for time and memory, the same planes and
# pictures byte for byte (same_as_host.py); only zynqtag-track's pose and the
# MAVLink values made from it may differ, by 1e-6 relative (libm and Eigen
# differ in the last bits). Frames: a rendered scene, and real camera frames of
# ../shared/real (640x480 and 316x160 JPEGs, 1280x720 PNG and JPEG);
# zynqtag-track on armhf reads PGM only (no OpenCV), so it gets the scene and
# the 640x480 photo as a PGM sequence (zt-a9-prepare), with two detector threads.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(zt_real ${PROJECT_SOURCE_DIR}/../shared/real)
set(zt_frames ${CMAKE_CURRENT_BINARY_DIR}/tools/frames)
add_test(NAME armhf.tools_frames COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools_frames.sh ${zt_frames}
  ${zt_real} $<TARGET_FILE:zynqtag-render> $<TARGET_FILE:zt-a9-prepare>)
set_tests_properties(armhf.tools_frames PROPERTIES FIXTURES_SETUP zt_armhf_frames LABELS armhf)
set(zt_same ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/same_as_host.py
  --armhf-build ${ZT_ARMHF_BUILD_DIR} --qemu ${ZT_QEMU_ARM})
set(zt_pics ${zt_frames}/scene.pgm ${zt_real}/apriltag_tag1_640_480.jpg ${zt_real}/apriltag_robots.jpg)
add_test(NAME armhf.zynqtag-detect_same_as_host COMMAND ${zt_same} --host $<TARGET_FILE:zynqtag-detect>
  --out ${CMAKE_CURRENT_BINARY_DIR}/tools/detect --drop timing_ms,memory_mb --
  --family tag36h11 --family tag16h5 --backend cpu --json ${zt_pics}
  ${zt_real}/2023_AprilTags_162_36_Straight.png)
add_test(NAME armhf.zynqtag-planes_same_as_host COMMAND ${zt_same} --host $<TARGET_FILE:zynqtag-planes>
  --out ${CMAKE_CURRENT_BINARY_DIR}/tools/planes --expect-files 18 -- --raw --out {out} ${zt_pics})
add_test(NAME armhf.zynqtag-bench_same_as_host COMMAND ${zt_same} --host $<TARGET_FILE:zynqtag-bench>
  --out ${CMAKE_CURRENT_BINARY_DIR}/tools/bench -- real ${zt_frames}/set --no-timing --json --list)
add_test(NAME armhf.zynqtag-track_same_as_host COMMAND ${zt_same} --host $<TARGET_FILE:zynqtag-track>
  --out ${CMAKE_CURRENT_BINARY_DIR}/tools/track
  --drop timing_ms,latency_ms,capture_us,time_usec,usec,stats --close pose,mavlink=1e-6 --
  --source ${zt_frames}/seq/%04d.pgm --json - --max-frames 2 --backend cpu --threads 2
  --heartbeat-rate 0 --stats 0 --tag-size 0.1 --camera 600,600,320,240)
set_tests_properties(armhf.zynqtag-detect_same_as_host armhf.zynqtag-planes_same_as_host
  armhf.zynqtag-bench_same_as_host armhf.zynqtag-track_same_as_host PROPERTIES
  FIXTURES_REQUIRED zt_armhf_frames LABELS armhf TIMEOUT 300)
