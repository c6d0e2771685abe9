# zt_cli: the command-line conventions of every program (cli.hpp, on Debian's
# CLI11) and their JSON output (output.hpp, on nlohmann-json). Host and armhf:
# both libraries are header-only and architecture-independent.
find_path(ZT_CLI11_INCLUDE CLI/CLI.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH)
find_path(ZT_NLOHMANN_INCLUDE nlohmann/json.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH)
if(NOT ZT_CLI11_INCLUDE OR NOT ZT_NLOHMANN_INCLUDE)
  message(FATAL_ERROR "CLI11 or nlohmann-json not found (libcli11-dev, nlohmann-json3-dev); run scripts/setup.sh")
endif()
# A cross build must not see the rest of the host's /usr/include: the two
# folders are linked into the build tree alone.
set(zt_tools_inc ${CMAKE_BINARY_DIR}/zt-tools-include)
file(MAKE_DIRECTORY ${zt_tools_inc})
file(CREATE_LINK ${ZT_CLI11_INCLUDE}/CLI ${zt_tools_inc}/CLI SYMBOLIC)
file(CREATE_LINK ${ZT_NLOHMANN_INCLUDE}/nlohmann ${zt_tools_inc}/nlohmann SYMBOLIC)
add_library(zt_cli STATIC cli.cpp bundle_arg.cpp)
target_include_directories(zt_cli SYSTEM PUBLIC ${zt_tools_inc})
target_include_directories(zt_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(zt_cli PRIVATE ZT_VERSION="${PROJECT_VERSION}")
target_link_libraries(zt_cli PUBLIC zynqtag PRIVATE zt_warnings)

# zt_media: pictures and videos read with one clear message per unreadable
# file (OpenCV: the host's, or for armhf the sysroot's).
if(OpenCV_FOUND)
  add_library(zt_media STATIC media.cpp)
  target_include_directories(zt_media PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(zt_media SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(zt_media PUBLIC zynqtag opencv_core opencv_imgcodecs PRIVATE zt_warnings)
endif()

# zt_install_program(TARGET SUMMARY): `make install` puts the program in bin/
# and its manual page, generated from --help and --version by help2man, in
# share/man/man1 (docs/cli.md).
find_program(ZT_HELP2MAN help2man)
function(zt_man_page target summary)
  if(NOT ZT_HELP2MAN OR ZT_CROSS_ARMHF)
    return()
  endif()
  set(man ${CMAKE_BINARY_DIR}/man/${target}.1)
  add_custom_command(OUTPUT ${man}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man
    COMMAND ${ZT_HELP2MAN} --no-info --no-discard-stderr --section 1 --name "${summary}"
            --output ${man} $<TARGET_FILE:${target}>
    DEPENDS ${target} VERBATIM)
  add_custom_target(${target}-man ALL DEPENDS ${man})
  install(FILES ${man} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endfunction()
function(zt_install_program target summary)
  install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  zt_man_page(${target} "${summary}")
endfunction()
