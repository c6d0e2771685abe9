# libzynqtag: one library assembled from one folder per responsibility under src/.
# Each part adds its sources and dependencies with target_sources /
# target_link_libraries on `zynqtag` in its own src/<part>/CMakeLists.txt.
add_library(zynqtag SHARED)
target_include_directories(zynqtag PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(zynqtag PUBLIC zt_shared PRIVATE zt_warnings)
# Only what the public headers mark ZT_EXPORT (zynqtag/export.h) is exported:
# the internals stay out of the ABI, so they can change without a new SONAME.
set_target_properties(zynqtag PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/zynqtag.map)
# ... and no instantiation of libstdc++'s templates (zynqtag.map says why).
target_link_options(zynqtag PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/zynqtag.map")

foreach(part planes accel detect pose install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${part}/CMakeLists.txt)
    add_subdirectory(src/${part})
  endif()
endforeach()
