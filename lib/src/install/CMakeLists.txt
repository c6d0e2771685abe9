# `make install` (cmake --install): the shared library with its SONAME, the
# public headers (lib/include/zynqtag/*, the shared include/zynqtag/*.h they
# include, and the uapi <linux/zynqtag.h>), a pkg-config file and a CMake
# package (find_package(zynqtag) -> zynqtag::zynqtag). Both are relocatable:
# `cmake --install build --prefix /some/where` gives a working package.
include(CMakePackageConfigHelpers)

get_target_property(zt_lib_type zynqtag TYPE)
set(zt_export_targets zynqtag zt_shared)
if(zt_lib_type STREQUAL "STATIC_LIBRARY")
  # A static libzynqtag carries its private link items (as $<LINK_ONLY>) in
  # its interface, so they must be exported too.
  list(APPEND zt_export_targets zt_warnings)
endif()

install(TARGETS ${zt_export_targets} EXPORT zynqtagTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/include/zynqtag
                  ${PROJECT_SOURCE_DIR}/include/zynqtag
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
install(FILES ${PROJECT_SOURCE_DIR}/kernel/uapi/linux/zynqtag.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/linux)

set(zt_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/zynqtag)
install(EXPORT zynqtagTargets NAMESPACE zynqtag:: DESTINATION ${zt_cmake_dir})
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/zynqtagConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/zynqtagConfig.cmake
  INSTALL_DESTINATION ${zt_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/zynqtagConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/zynqtagConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/zynqtagConfigVersion.cmake
  DESTINATION ${zt_cmake_dir})

# pkg-config: the prefix is found from the .pc file's own place.
file(RELATIVE_PATH zt_pc_to_prefix /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" zt_pc_to_prefix "${zt_pc_to_prefix}")
set(ZT_PC_PRIVATE_LIBS "-lpthread")
if(zt_lib_type STREQUAL "STATIC_LIBRARY")
  string(APPEND ZT_PC_PRIVATE_LIBS " -lstdc++")
endif()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/zynqtag.pc.in ${CMAKE_CURRENT_BINARY_DIR}/zynqtag.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/zynqtag.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
