# libzynqtag's accelerator API: backends (V4L2 m2m, CPU), dmabuf allocators,
# camera source, the C API.
find_package(Threads REQUIRED)
target_sources(zynqtag PRIVATE
  accel.cpp
  camera_source.cpp
  c_api.cpp
  cpu_backend.cpp
  dmabuf.cpp
  unique_fd.cpp
  v4l2_backend.cpp
  v4l2_device.cpp)
target_link_libraries(zynqtag PRIVATE Threads::Threads)

# libdrm for the DRM dumb allocator on the host. The armhf cross build has no
# target libdrm; there dmabuf.cpp issues the same DRM ioctls itself.
if(NOT ZT_CROSS_ARMHF)
  pkg_check_modules(LIBDRM IMPORTED_TARGET libdrm)
endif()
if(LIBDRM_FOUND)
  target_link_libraries(zynqtag PRIVATE PkgConfig::LIBDRM)
  target_compile_definitions(zynqtag PRIVATE ZT_HAVE_LIBDRM=1)
  set(ZT_PC_REQUIRES_PRIVATE "libdrm" CACHE INTERNAL "pkg-config Requires.private of zynqtag")
else()
  set(ZT_PC_REQUIRES_PRIVATE "" CACHE INTERNAL "pkg-config Requires.private of zynqtag")
endif()
