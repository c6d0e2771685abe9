# The command-line conventions of the programs (docs/cli.md), end to end.
if(ZT_CROSS_ARMHF)
  return()
endif()
add_test(NAME cli.conventions COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
  ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(cli.conventions PROPERTIES LABELS cli TIMEOUT 300)
