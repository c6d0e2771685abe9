# `make install` gives a usable package: install into a temporary prefix and
# build an example outside the tree against it (CMake package and pkg-config).
if(ZT_CROSS_ARMHF)
  return()
endif()
add_test(NAME install.example_builds_against_installed_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/example)
set_tests_properties(install.example_builds_against_installed_package PROPERTIES TIMEOUT 300)

