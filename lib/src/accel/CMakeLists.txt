# libzynqtag's accelerator API: backends (V4L2 m2m, CPU), dmabuf allocators,
# camera source, the JPEG decoder of MJPEG cameras, the C API.
find_package(Threads REQUIRED)
target_sources(zynqtag PRIVATE
  accel.cpp
  camera_source.cpp
  capture_format.cpp
  c_api.cpp
  cpu_backend.cpp
  dmabuf.cpp
  jpeg_gray.cpp
  unique_fd.cpp
  v4l2_backend.cpp
  v4l2_device.cpp)
target_link_libraries(zynqtag PRIVATE Threads::Threads)

# libdrm for the DRM dumb allocator. Host: pkg-config. armhf: libdrm2:armhf by
# multiarch (its -dev package cannot be co-installed with the amd64 one, so the
# cross build takes the architecture-independent headers of /usr/include/libdrm
# and links the armhf shared object by its full name, as lib/src/detect does for
# libapriltag). Without it dmabuf.cpp issues the same DRM ioctls itself.
set(ZT_PC_REQUIRES_PRIVATE "" CACHE INTERNAL "pkg-config Requires.private of zynqtag")
if(NOT ZT_CROSS_ARMHF)
  pkg_check_modules(LIBDRM IMPORTED_TARGET libdrm)
  if(LIBDRM_FOUND)
    target_link_libraries(zynqtag PRIVATE PkgConfig::LIBDRM)
    target_compile_definitions(zynqtag PRIVATE ZT_HAVE_LIBDRM=1)
    set(ZT_PC_REQUIRES_PRIVATE "libdrm" CACHE INTERNAL "pkg-config Requires.private of zynqtag")
  endif()
else()
  find_path(ZT_DRM_INCLUDE xf86drm.h PATHS /usr/include/libdrm /usr/include
    NO_CMAKE_FIND_ROOT_PATH NO_DEFAULT_PATH)
  find_path(ZT_DRM_UAPI_INCLUDE drm.h PATHS /usr/include/libdrm NO_CMAKE_FIND_ROOT_PATH NO_DEFAULT_PATH)
  find_library(ZT_DRM_LIB NAMES drm libdrm.so.2 PATHS /usr/lib/arm-linux-gnueabihf
    NO_CMAKE_FIND_ROOT_PATH NO_DEFAULT_PATH)
  if(ZT_DRM_INCLUDE AND ZT_DRM_UAPI_INCLUDE AND ZT_DRM_LIB)
    # Only dmabuf.cpp gets /usr/include/libdrm (for drm.h); xf86drm.h itself is in
    # /usr/include, which Debian's multiarch cross compilers search after their own.
    set_property(SOURCE dmabuf.cpp TARGET_DIRECTORY zynqtag APPEND PROPERTY INCLUDE_DIRECTORIES
      ${ZT_DRM_UAPI_INCLUDE})
    set_property(SOURCE dmabuf.cpp TARGET_DIRECTORY zynqtag APPEND PROPERTY COMPILE_DEFINITIONS
      ZT_HAVE_LIBDRM=1)
    target_link_libraries(zynqtag PRIVATE ${ZT_DRM_LIB})
    message(STATUS "libzynqtag (armhf): DRM allocator through libdrm (${ZT_DRM_LIB})")
  else()
    message(STATUS "libzynqtag (armhf): no libdrm2:armhf, DRM allocator on raw ioctls")
  endif()
endif()

# libjpeg-turbo for MJPEG / JPEG cameras (host: pkg-config libjpeg, Debian's
# libjpeg62-turbo-dev). Without it the library still builds and refuses those
# formats by name. Only jpeg_gray.cpp sees the define, so the two builds share
# every other object.
option(ZT_JPEG "decode MJPEG / JPEG cameras with libjpeg-turbo when found" ON)
if(ZT_JPEG AND NOT ZT_CROSS_ARMHF)
  pkg_check_modules(LIBJPEG IMPORTED_TARGET libjpeg)
endif()
if(LIBJPEG_FOUND)
  target_link_libraries(zynqtag PRIVATE PkgConfig::LIBJPEG)
  set_property(SOURCE jpeg_gray.cpp TARGET_DIRECTORY zynqtag APPEND PROPERTY COMPILE_DEFINITIONS
    ZT_HAVE_LIBJPEG=1)
  set(ZT_PC_REQUIRES_PRIVATE "${ZT_PC_REQUIRES_PRIVATE} libjpeg" CACHE INTERNAL
    "pkg-config Requires.private of zynqtag")
  message(STATUS "libzynqtag: MJPEG / JPEG cameras through libjpeg-turbo ${LIBJPEG_VERSION}")
else()
  message(STATUS "libzynqtag: no libjpeg-turbo, MJPEG / JPEG cameras refused")
endif()
