# Host tests, one folder per component. tests/vm is the QEMU bench (make vm-test),
# not a CMake part.
foreach(part planes hls accel detect pose render install cli fuzz armhf a9 format track capi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
