# Command-line programs; each lands in build/bin/.
foreach(tool common planes bench detect render a9 track)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
