# Host tests, one folder per component. tests/vm is the QEMU bench (make vm-test),
# not a CMake part.
#
# Tests labelled `asan` also run in the ASan + UBSan build (make sanitize-asan),
# those labelled `tsan` in the TSan build (make sanitize-tsan; mk/sanitize.mk):
# each folder labels its tests and adds their programs to zt_asan_tests /
# zt_tsan_tests, the targets those builds make (and nothing else).
# Test programs land in build/tests/bin: build/bin holds what users run.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)

add_custom_target(zt_asan_tests)
add_custom_target(zt_tsan_tests)

# zt_gtest_labels(LIST LABEL...): the labels of the tests a
# gtest_discover_tests(... TEST_LIST LIST) call finds (its PROPERTIES cannot
# carry a list: "a;b" arrives as two arguments).
function(zt_gtest_labels list)
  set(f ${CMAKE_CURRENT_BINARY_DIR}/${list}_labels.cmake)
  file(WRITE ${f} "if(${list})\n  set_tests_properties(\${${list}} PROPERTIES LABELS \"${ARGN}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${f})
endfunction()
# make armhf's sysroot of Debian's armhf packages: the armhf programs' last
# library directory under qemu-arm, for the libraries multiarch may not have
# (libjpeg62-turbo:armhf).
set(ZT_ARMHF_TEST_SYSROOT ${CMAKE_BINARY_DIR}/armhf-sysroot CACHE PATH "make armhf's sysroot")
set(zt_armhf_sysroot_lib ${ZT_ARMHF_TEST_SYSROOT}/usr/lib/arm-linux-gnueabihf)

foreach(part planes hls accel detect pose render install cli fuzz armhf a9 format track capi python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
