# OpenCV for the armhf cross build, from the sysroot of Debian's armhf packages
# that `make armhf` unpacks (tests/vm/fetch.sh sysroot; pinned in
# tests/vm/pins.txt). Debian's OpenCVConfig.cmake is not used: it checks that
# the files of all of OpenCV's modules exist, and the sysroot holds only the
# modules the programs link. Defines what find_package(OpenCV) would for them:
# the imported targets opencv_<module>, OpenCV_LIBS, OpenCV_INCLUDE_DIRS,
# OpenCV_VERSION, OpenCV_FOUND.
#
#   ZT_ARMHF_SYSROOT   the unpacked root (usr/include/opencv4, usr/lib/arm-linux-gnueabihf)
set(zt_cv_multi arm-linux-gnueabihf)
set(zt_cv_libdir ${ZT_ARMHF_SYSROOT}/usr/lib/${zt_cv_multi})
set(zt_cv_include ${ZT_ARMHF_SYSROOT}/usr/include/opencv4)
if(NOT EXISTS ${zt_cv_include}/opencv2/core/version.hpp)
  message(FATAL_ERROR "ZT_ARMHF_SYSROOT=${ZT_ARMHF_SYSROOT} has no OpenCV headers: "
    "`make armhf` unpacks it (tests/vm/fetch.sh sysroot)")
endif()
file(STRINGS ${zt_cv_include}/opencv2/core/version.hpp zt_cv_ver
  REGEX "^#define CV_VERSION_(MAJOR|MINOR|REVISION) ")
string(REGEX REPLACE ".*MAJOR +([0-9]+).*MINOR +([0-9]+).*REVISION +([0-9]+).*" "\\1.\\2.\\3"
  OpenCV_VERSION "${zt_cv_ver}")

# the modules the programs link, and those these load themselves
set(zt_cv_modules core imgproc imgcodecs videoio calib3d features2d flann)
set(OpenCV_LIBS)
foreach(m IN LISTS zt_cv_modules)
  find_library(ZT_OPENCV_${m} NAMES libopencv_${m}.so.${OpenCV_VERSION}
    PATHS ${zt_cv_libdir} NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
  if(NOT ZT_OPENCV_${m})
    message(FATAL_ERROR "libopencv_${m}.so.${OpenCV_VERSION} not in ${zt_cv_libdir}")
  endif()
  add_library(opencv_${m} SHARED IMPORTED)
  set_target_properties(opencv_${m} PROPERTIES IMPORTED_LOCATION ${ZT_OPENCV_${m}}
    INTERFACE_INCLUDE_DIRECTORIES ${zt_cv_include})
  list(APPEND OpenCV_LIBS opencv_${m})
endforeach()
# The libraries OpenCV's modules load (libgdal, libavcodec, ...) are found in
# the sysroot at link time (-rpath-link, every program and library), and at run
# time where the loader looks by itself (the board's /usr/lib, or the sysroot
# as qemu-arm's -L): the sysroot's folder counts as the platform's, so CMake
# puts it in no RPATH.
foreach(kind EXE SHARED)
  string(APPEND CMAKE_${kind}_LINKER_FLAGS " -Wl,-rpath-link,${zt_cv_libdir}:${ZT_ARMHF_SYSROOT}/lib/${zt_cv_multi}:${ZT_ARMHF_SYSROOT}/usr/lib:${ZT_ARMHF_SYSROOT}/lib")
endforeach()
list(APPEND CMAKE_C_IMPLICIT_LINK_DIRECTORIES ${zt_cv_libdir})
list(APPEND CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES ${zt_cv_libdir})
set(OpenCV_INCLUDE_DIRS ${zt_cv_include})
set(OpenCV_FOUND TRUE)
message(STATUS "OpenCV ${OpenCV_VERSION} for armhf: ${ZT_ARMHF_SYSROOT}")
