# The detector: edges, clusters, segments, quads, decode on the planes.
# Tag families come from Debian's libapriltag (also for armhf: libapriltag3:armhf
# via multiarch; its -dev package cannot be co-installed with the amd64 one, so
# the cross build uses the architecture-independent headers from /usr/include and
# links the armhf shared object by its full name).
# One file per stage (pipeline.hpp names the data passed between them).
target_sources(zynqtag PRIVATE
  detector.cpp
  edges.cpp
  clusters.cpp
  segments.cpp
  chains.cpp
  quads.cpp
  decode_stage.cpp
  decode.cpp
  reconcile.cpp
  geometry.cpp
  family.cpp
  workers.cpp
  c_api.cpp)

find_path(ZT_APRILTAG_INCLUDE apriltag.h PATHS /usr/include/apriltag NO_CMAKE_FIND_ROOT_PATH NO_DEFAULT_PATH)
if(ZT_CROSS_ARMHF)
  find_library(ZT_APRILTAG_LIB NAMES apriltag libapriltag.so.3
    PATHS /usr/lib/arm-linux-gnueabihf NO_CMAKE_FIND_ROOT_PATH NO_DEFAULT_PATH)
else()
  find_library(ZT_APRILTAG_LIB NAMES apriltag)
endif()
if(NOT ZT_APRILTAG_INCLUDE OR NOT ZT_APRILTAG_LIB)
  message(FATAL_ERROR "libapriltag not found (host: libapriltag-dev; armhf: libapriltag3:armhf); run scripts/setup.sh")
endif()
# apriltag's headers are not warning-clean: include them as system headers.
target_include_directories(zynqtag SYSTEM PRIVATE ${ZT_APRILTAG_INCLUDE})
target_link_libraries(zynqtag PRIVATE ${ZT_APRILTAG_LIB})
find_package(Threads REQUIRED)
target_link_libraries(zynqtag PUBLIC Threads::Threads)
