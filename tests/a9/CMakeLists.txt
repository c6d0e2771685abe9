# The A9 cost model's plugin (tools/a9/a9prof.c) checked against QEMU's own
# example plugins from the same Debian source package. The plugins are built
# by `make a9-plugins` (make test runs it through `make a9-model`); the
# workload is cross-compiled here with the armhf compiler.
find_program(ZT_ARMHF_CC arm-linux-gnueabihf-gcc)
if(ZT_ARMHF_CC)
  set(zt_a9_xcheck ${CMAKE_CURRENT_BINARY_DIR}/crosscheck-armhf)
  add_custom_command(OUTPUT ${zt_a9_xcheck}
    COMMAND ${ZT_ARMHF_CC} -O2 -mcpu=cortex-a9 -mfpu=neon -mfloat-abi=hard
            -o ${zt_a9_xcheck} ${CMAKE_CURRENT_SOURCE_DIR}/crosscheck.c
    DEPENDS crosscheck.c VERBATIM)
  add_custom_target(zt_a9_crosscheck ALL DEPENDS ${zt_a9_xcheck})
  add_test(NAME a9.plugin_agrees_with_qemu
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plugins_agree.sh ${CMAKE_BINARY_DIR}/a9/plugins
            ${zt_a9_xcheck})
  set_tests_properties(a9.plugin_agrees_with_qemu PROPERTIES LABELS a9 TIMEOUT 300)
endif()
