# zynqtag-track: MAVLink checked by node-mavlink (an independent decoder and
# serializer from npm, installed into the build tree by `make track-npm`,
# part of make test's set-up) over UDP from an image sequence, from a video
# file, and over a serial pseudo-terminal (socat); unit tests of the encoder
# and the frame conversions; the configuration file's errors; --bundle FILE:NAME.
# the VM bench's UDP receiver (armhf, in the guest; tests/vm/guest.d/track.sh)
add_executable(zt-udp-recv udp_recv.c)
target_compile_options(zt-udp-recv PRIVATE -std=c99 -Wall -Wextra -Werror)
# the VM bench's MJPEG camera: JPEG frames written into v4l2loopback's output
# (armhf, in the guest; tests/vm/guest.d/mjpeg.sh)
add_executable(zt-mjpeg-out mjpeg_out.c)
target_compile_options(zt-mjpeg-out PRIVATE -std=c99 -Wall -Wextra -Werror)
if(ZT_CROSS_ARMHF)
  return()
endif()
add_executable(zt-track-make-video make_video.cpp)
target_link_libraries(zt-track-make-video PRIVATE zt_warnings ${OpenCV_LIBS})
target_include_directories(zt-track-make-video SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

find_program(ZT_NODE node)
set(ZT_NODE_MODULES ${CMAKE_BINARY_DIR}/npm/node_modules CACHE PATH "node-mavlink's node_modules (make track-npm)")
foreach(mode udp serial video)
  add_test(NAME track.mavlink_${mode}
    COMMAND ${ZT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_mavlink.cjs --mode ${mode}
            --bin ${CMAKE_BINARY_DIR}/bin --make-video $<TARGET_FILE:zt-track-make-video> --work ${CMAKE_CURRENT_BINARY_DIR}/${mode}
            --node-modules ${ZT_NODE_MODULES})
  set_tests_properties(track.mavlink_${mode} PROPERTIES LABELS track TIMEOUT 300
    PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed")
endforeach()

add_test(NAME track.config COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_config.sh
  ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/config)
set_tests_properties(track.config PROPERTIES LABELS track TIMEOUT 300
  PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed")

add_test(NAME track.bundle COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_bundle.sh
  ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/bundle)
set_tests_properties(track.bundle PROPERTIES LABELS track TIMEOUT 300
  PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed")

# the armhf build (make armhf) under qemu-arm sends what the host build sends
set(ZT_TRACK_ARMHF_DIR ${PROJECT_SOURCE_DIR}/build-armhf CACHE PATH "the `make armhf` build directory")
find_program(ZT_QEMU_ARM_TRACK qemu-arm)
add_test(NAME track.armhf_same_as_host COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/armhf_same.sh
  ${CMAKE_BINARY_DIR}/bin ${ZT_TRACK_ARMHF_DIR} ${ZT_QEMU_ARM_TRACK} ${CMAKE_CURRENT_BINARY_DIR}/armhf
  ${zt_armhf_sysroot_lib})
set_tests_properties(track.armhf_same_as_host PROPERTIES LABELS "track;armhf" TIMEOUT 300
  PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed")

# the frame path allocates nothing: every malloc counted by an LD_PRELOAD'ed
# counter over two runs of different lengths (not under the sanitizers, whose
# runtime must come first in the process)
if(NOT ZT_SANITIZE)
  add_library(zt_count_malloc_preload MODULE count_malloc_preload.c)
  target_compile_options(zt_count_malloc_preload PRIVATE -std=gnu11 -Wall -Wextra -Werror)
  target_link_libraries(zt_count_malloc_preload PRIVATE ${CMAKE_DL_LIBS})
  add_test(NAME track.no_alloc_per_frame COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_no_alloc.sh
    ${CMAKE_BINARY_DIR}/bin $<TARGET_FILE:zt_count_malloc_preload> ${CMAKE_CURRENT_BINARY_DIR}/no_alloc)
  set_tests_properties(track.no_alloc_per_frame PROPERTIES LABELS track TIMEOUT 300
    PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed")
endif()
