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
# libjpeg62-turbo-dev; armhf: libjpeg62-turbo:armhf, from the sysroot or by
# multiarch, with the host's headers: the -dev packages of two architectures
# cannot be co-installed, and the one multiarch header, jconfig.h, holds
# version and feature macros only, so the host's is copied beside the build).
# Without it the library still builds and refuses those formats by name. Only
# jpeg_gray.cpp sees the define, so the two builds share every other object.
option(ZT_JPEG "decode MJPEG / JPEG cameras with libjpeg-turbo when found" ON)
set(zt_jpeg_found OFF)
if(ZT_JPEG AND NOT ZT_CROSS_ARMHF)
  pkg_check_modules(LIBJPEG IMPORTED_TARGET libjpeg)
  if(LIBJPEG_FOUND)
    target_link_libraries(zynqtag PRIVATE PkgConfig::LIBJPEG)
    set(ZT_PC_REQUIRES_PRIVATE "${ZT_PC_REQUIRES_PRIVATE} libjpeg" CACHE INTERNAL
      "pkg-config Requires.private of zynqtag")
    set(zt_jpeg_found ON)
    set(zt_jpeg_what "libjpeg-turbo ${LIBJPEG_VERSION}")
  endif()
elseif(ZT_JPEG)
  find_library(ZT_JPEG_LIB NAMES libjpeg.so.62 PATHS
    ${ZT_ARMHF_SYSROOT}/usr/lib/arm-linux-gnueabihf /usr/lib/arm-linux-gnueabihf
    NO_CMAKE_FIND_ROOT_PATH NO_DEFAULT_PATH)
  find_path(ZT_JPEG_INCLUDE jpeglib.h PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH NO_DEFAULT_PATH)
  file(GLOB zt_jconfig /usr/include/*-linux-gnu*/jconfig.h)
  if(ZT_JPEG_LIB AND ZT_JPEG_INCLUDE AND zt_jconfig)
    list(GET zt_jconfig 0 zt_jconfig)
    configure_file(${zt_jconfig} ${CMAKE_CURRENT_BINARY_DIR}/jpeg-armhf/jconfig.h COPYONLY)
    set_property(SOURCE jpeg_gray.cpp TARGET_DIRECTORY zynqtag APPEND PROPERTY INCLUDE_DIRECTORIES
      ${CMAKE_CURRENT_BINARY_DIR}/jpeg-armhf)
    target_link_libraries(zynqtag PRIVATE ${ZT_JPEG_LIB})
    set(zt_jpeg_found ON)
    set(zt_jpeg_what "${ZT_JPEG_LIB}")
  endif()
endif()
if(zt_jpeg_found)
  set_property(SOURCE jpeg_gray.cpp TARGET_DIRECTORY zynqtag APPEND PROPERTY COMPILE_DEFINITIONS
    ZT_HAVE_LIBJPEG=1)
  message(STATUS "libzynqtag: MJPEG / JPEG cameras through ${zt_jpeg_what}")
else()
  message(STATUS "libzynqtag: no libjpeg-turbo, MJPEG / JPEG cameras refused")
endif()
