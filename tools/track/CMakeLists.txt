# zynqtag-track: camera or video in, MAVLink 2 and JSON Lines out (host and
# armhf; the command line is tools/common's zt_cli, on CLI11). Video files and
# non-PGM images are read through OpenCV in the host build; PGM images and V4L2
# cameras need nothing but the library, and the armhf build stays so (on the
# board, and in the VM bench's guest, it runs without OpenCV).
add_library(zt_mavlink STATIC mavlink.cpp)
target_include_directories(zt_mavlink PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(zt_mavlink PRIVATE zt_warnings)

add_executable(zynqtag-track main.cpp flight.cpp link.cpp source.cpp)
target_link_libraries(zynqtag-track PRIVATE zynqtag zt_mavlink zt_cli zt_warnings)
target_compile_definitions(zynqtag-track PRIVATE ZT_VERSION="${PROJECT_VERSION}")
if(OpenCV_FOUND AND NOT ZT_CROSS_ARMHF)
  target_compile_definitions(zynqtag-track PRIVATE ZT_TRACK_OPENCV)
  target_link_libraries(zynqtag-track PRIVATE ${OpenCV_LIBS})
  target_include_directories(zynqtag-track SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
zt_install_program(zynqtag-track "AprilTags from a camera or video to an autopilot (MAVLink 2)")

# the boot service and an example configuration (docs/board.md)
configure_file(zynqtag-track.service.in ${CMAKE_CURRENT_BINARY_DIR}/zynqtag-track.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/zynqtag-track.service
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/systemd/system)
install(FILES track.toml.example DESTINATION ${CMAKE_INSTALL_DATADIR}/zynqtag)

# zynqtag-bench track runs this program
if(TARGET zynqtag-bench)
  add_dependencies(zynqtag-bench zynqtag-track)
endif()
